"""The driver kinds a `.sculpt` file declares: what each drives or reads, and its parameters with their bounds.

Drivers sit between a node and its actuator, or smooth a sensor (thesis
4.5.2, appendix C; docs/drivers.md). Their parameters have one home, here:
the compiler takes its options from these rows, and the driver banks in
sculptor/drivers/ check the values they are given against the same rows,
so a value `validate` accepts is one the driver runs (issue 18, defect 4).
"""

from __future__ import annotations

from dataclasses import dataclass

from sculptor import devices
from sculptor.devices.base import REQUIRED, Property


@dataclass(frozen=True)
class DriverKind:
    """One kind of driver.

    ``target`` names the option that says what it drives (``drives``, an
    actuator whose kind names this driver) or reads (``reads``, a sensor
    channel); ``target_meaning`` says it in words (for a driver that drives,
    made from the kinds that name it). ``properties`` are its parameters: all of them go into the
    graph's ``Driver.params``. ``capped_by_device`` maps parameters that
    default to the same-named option of the device it drives and may not
    exceed it (an SMA controller's ``max_level``, E306) to what that option
    is, in words; ``title`` is the kind in a sentence.
    """

    name: str
    title: str
    meaning: str
    target: str
    target_meaning: str
    properties: tuple[Property, ...]
    capped_by_device: tuple[tuple[str, str], ...] = ()

    @property
    def options(self) -> tuple[Property, ...]:
        """Every option of its declaration: the target, then the parameters."""
        meaning = self.target_meaning
        if not meaning:  # what it drives: every kind that names it as its driver
            titles = [devices.kind(k).title for k in devices.driven_by(self.name)]
            meaning = f"the {' or '.join(filter(None, (', '.join(titles[:-1]), titles[-1])))} it drives"
        return (Property(self.target, "ref", REQUIRED, meaning, shown_default="required"),) + self.properties

    def param(self, name: str) -> Property:
        return next(p for p in self.properties if p.name == name)


LED_DRIVER = DriverKind(
    "led_driver", "LED driver", "the exponential brightness ramp of thesis C.15", "drives", "",
    (Property("rate", "number", 0.05, "ramp rate: the output moves toward the target by this fraction of its level "
              "each 20 ms step (thesis C.15; 0.05 Light, 0.1 Reflex); below 1, since a fraction of 1 would switch an "
              "LED off in one step", lo=0, hi=1, lo_open=True, hi_open=True),),
)

SMA_CONTROLLER = DriverKind(
    "sma_controller", "SMA controller", "a PI loop on a modelled wire temperature (thesis C.1)", "drives", "",
    (
        Property("k_heat", "number", 1.0, "heating constant of the internal temperature model "
                 "T += (K_heat u - K_cool T) dt (thesis C.1)", lo=0, lo_open=True),
        Property("k_cool", "number", 0.22, "cooling constant of the same model", lo=0, lo_open=True),
        Property("kp", "number", 12.0, "proportional gain of the PI control of u toward the target temperature", lo=0),
        Property("ki", "number", 0.0001, "integral gain", lo=0),
        Property("max_level", "level", None, "highest output level; above the wire's continuous limit is an error "
                 "(`E306`)", lo=0, hi=1, lo_open=True, shown_default="the wire's `max_level`"),
    ),
    capped_by_device=(("max_level", "the wire's continuous limit"),),
)

AVERAGE = DriverKind(
    "average", "Average", "the sliding mean of a sensor channel", "reads",
    "the input channel it averages (one accelerometer axis, not the whole accelerometer)",
    (Property("window", "int", 1, "samples averaged", lo=1),),
)

DRIVERS: dict[str, DriverKind] = {d.name: d for d in (LED_DRIVER, SMA_CONTROLLER, AVERAGE)}
"""Every driver kind, by name."""

WRITERS = tuple(name for name, d in DRIVERS.items() if d.target == "drives")
"""The driver kinds a node writes through (``led_driver``, ``sma_controller``)."""

READERS = tuple(name for name, d in DRIVERS.items() if d.target == "reads")
"""The driver kinds that read a sensor channel (``average``)."""
