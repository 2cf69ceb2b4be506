"""What a device kind is: the one record every part of sculptor reads about it.

A kind module (one per kind: led.py, sma_wire.py ...) defines one
:class:`DeviceKind`: its properties with types, units, bounds and defaults;
its checks; what it lowers to in the runtime graph; its role in the
simulated physics; its wiring needs on a board; the driver that drives it.
The compiler, the graph, the drivers, the simulator and the Teensy backend
all read these records (docs/devices.md, "Adding a device kind"). No
numpy, no lark here: everything that reads a kind can import it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from sculptor.bounds import within

REQUIRED = object()
"""The default of a property that must be given."""


@dataclass(frozen=True)
class Property:
    """One option of a declaration, as the language takes it and the docs show it.

    ``type`` is one of the language's (sculptor.lang.options.TYPES: ``time``,
    ``level`` (0..1, or a percentage), ``number``, ``int``, ``pin`` ...).
    Times are in seconds, levels 0..1; ``lo``/``hi`` bound the value (None: unbounded),
    ``lo_open``/``hi_open`` exclude the end itself.
    """

    name: str
    type: str
    default: Any
    meaning: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] = ()
    shown_default: str = ""  # the default as the docs write it, when it is not a plain value ("by kind")

    def admits(self, x: float) -> bool:
        """Whether the finite number ``x`` lies within the bounds."""
        return within(x, self.lo, self.hi, self.lo_open, self.hi_open)

    def interval(self) -> str:
        """The bounds as maths: ``(0, 1)``, ``[1, inf)``."""
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{'(' if self.lo_open or self.lo is None else '['}{lo}, {hi}{')' if self.hi_open or self.hi is None else ']'}"


@dataclass(frozen=True)
class Problem:
    """What a kind's check found: a diagnostic code, message and hint, and the option it is about."""

    code: str
    message: str
    hint: str
    option: str | None = None


@dataclass(frozen=True)
class BoardLimits:
    """What a kind's check may know of the board its device is on (the board's SMA ceilings, in ms)."""

    name: str
    ceilings: Any  # sculptor.safety.ceilings.Ceilings, or None when the board's own options are broken


Check = Callable[[str, Mapping[str, Any], BoardLimits], list[Problem]]
"""A kind's own check: (device name, its option values, its board) -> problems."""


@dataclass(frozen=True)
class DeviceKind:
    """One kind of device.

    Attributes
    ----------
    name : str
        The declaration keyword (``sma_wire``).
    title : str
        The kind in a sentence (``SMA wire``).
    direction : "input" or "output"
        A sensor is read, an actuator is written.
    meaning : str
        One line for the docs and the editor's hover.
    units, default_range : str, (float, float)
        The raw values' units (``level``, ``counts``, ``g``) and their default range.
    axes : tuple of str
        Channels beyond one: an accelerometer's ``x``, ``y``, ``z`` (named ``device.x`` ...).
    properties : tuple of Property
        Options of its own, beyond those of every device (:data:`DEVICE_PROPERTIES`).
    driver : str or None
        The driver kind that drives it (docs/drivers.md), or None for a sensor.
    direct : bool
        Whether a node may write it without its driver (an SMA wire may not: E305).
    big : bool
        A "big output" a cluster's activity node counts by default (thesis 5.3: its 9 per cluster).
    board_kind, port_class : str
        Its kind in the board protocol (docs/protocol.md) and the class of port it sits on
        (sculptor.devices.board: ``pwm``, ``adc``, ``mux``).
    sim_role : str
        What the simulated physics does with it (docs/simulation.md): ``light``, ``motor``,
        ``wire``, ``light_sensor``, ``ir``, ``fin_sensor``.
    sim_brightness : float or None
        A light's brightness relative to a high-power LED (None: the physics' own constant).
    sim_front : bool
        Its unit hangs in the front row of a board when the file gives no positions.
    checks : tuple of Check
        The kind's own whole-declaration checks.
    lowered : callable or None
        Its option values -> the kind's own fields of the graph's Device (``{"sma": SmaLimits}``).
    min_node_period : callable or None
        Its option values -> the shortest period of a node that drives it (E304), or None.
    """

    name: str
    title: str
    direction: Literal["input", "output"]
    meaning: str
    units: str
    default_range: tuple[float, float]
    board_kind: str
    port_class: str
    sim_role: str
    axes: tuple[str, ...] = ()
    properties: tuple[Property, ...] = ()
    driver: str | None = None
    direct: bool = True
    big: bool = False
    sim_brightness: float | None = None
    sim_front: bool = False
    checks: tuple[Check, ...] = ()
    lowered: Callable[[Mapping[str, Any]], dict[str, Any]] | None = None
    min_node_period: Callable[[Mapping[str, Any]], float | None] | None = None

    def channels(self, device: str) -> tuple[str, ...]:
        """The channels a device of this kind owns."""
        return tuple(f"{device}.{a}" for a in self.axes) if self.axes else (device,)

    @property
    def is_sensor(self) -> bool:
        return self.direction == "input"


DEVICE_PROPERTIES = (
    Property("board", "ref", None, "the board the device is wired to", shown_default="the only board in scope"),
    Property("pin", "pin", None, "port/pin label on the board (`3`, `\"A0\"`, `\"pwm4\"`, `\"mux1\"`); a pin is "
             "used by one device per board and must name a port of the board for the device's kind (`E314`; "
             "docs/hardware.md lists the ports)"),
    Property("address", "int", None, "I2C bus address, 0..127 (`0x53` for an ADXL345)", lo=0, hi=127),
    Property("range", "range", None, "raw value range; inputs are normalised to 0..1 with it before a CBLA engine "
             "sees them", shown_default="by kind"),
    Property("position", "position", None, "(x, y, z) or (x, y) in metres; used by the simulator and the proximal "
             "activation metrics"),
)
"""The options every device takes."""
