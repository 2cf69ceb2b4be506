"""The sculpture as the physics sees it: devices with a kind, a board, a unit and a place.

Kept independent of the runtime graph so the physics can be built and tested
on its own; :mod:`sculptor.backends.sim.from_graph` is the one adapter.
"""

from __future__ import annotations

from dataclasses import dataclass

from sculptor import devices
from sculptor.devices import sma_wire
from sculptor.safety.ceilings import DEFAULT_CEILINGS, Ceilings

AXES = ("x", "y", "z")
"""The axes of a Fin's accelerometer, in the order the physics keeps them."""


@dataclass(frozen=True)
class SmaSpec:
    """Physical limits of one SMA wire, from which its thermal constants follow.

    Attributes
    ----------
    max_on_time : float
        Seconds at full power from cold until the wire reaches its limit.
    cooldown : float
        Seconds to cool from the limit back to 5 % of it (fin at rest).
    """

    max_on_time: float = sma_wire.MAX_ON_TIME.default
    cooldown: float = sma_wire.COOLDOWN.default


@dataclass(frozen=True)
class SimDevice:
    """One physical device.

    Attributes
    ----------
    name : str
        Qualified device name, e.g. ``c1.f0.ir_f``.
    kind : str
        A device kind (sculptor.devices); its ``sim_role`` says what the physics does with it.
    board : str
        The board that drives or samples it.
    unit : str
        Devices of one unit belong together physically (a Fin's wires,
        accelerometer, IR sensors and motor; a Light's LED and sensor).
    position : tuple of float
        x, y, z in metres; y < 0 is the visitors' side, z is up.
    channels : tuple of str
        The channels it owns (one, or one per accelerometer axis).
    axes : tuple of str
        Accelerometer axes, in the order of ``channels``; empty otherwise.
    facing : tuple of float
        Plan direction (x, y) an IR sensor looks in.
    sma : SmaSpec or None
        Limits of an ``sma_wire``.
    """

    name: str
    kind: str
    board: str
    unit: str
    position: tuple[float, float, float]
    channels: tuple[str, ...]
    axes: tuple[str, ...] = ()
    facing: tuple[float, float] = (0.0, -1.0)
    sma: SmaSpec | None = None

    @property
    def role(self) -> str:
        """What the physics does with it: its kind's ``sim_role`` (``light``, ``wire``, ``ir`` ...)."""
        return devices.kind(self.kind).sim_role

    @property
    def is_output(self) -> bool:
        return devices.kind(self.kind).direction == "output"


@dataclass(frozen=True)
class SimSculpture:
    """All devices of a sculpture; order is kept and defines array order.

    ``declared_boards`` lists boards that may have no devices (they still
    exchange, with nothing to read); boards of devices are added to them.
    ``ceilings`` gives a board's SMA ceilings (default: the firmware's).
    """

    devices: tuple[SimDevice, ...]
    declared_boards: tuple[str, ...] = ()
    ceilings: tuple[tuple[str, Ceilings], ...] = ()

    def board_ceilings(self, board: str) -> Ceilings:
        return dict(self.ceilings).get(board, DEFAULT_CEILINGS)

    @property
    def boards(self) -> tuple[str, ...]:
        """Board names: the declared ones, then those of devices, in first-seen order."""
        return tuple(dict.fromkeys(self.declared_boards + tuple(d.board for d in self.devices)))
