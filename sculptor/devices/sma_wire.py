"""``sma_wire``: a shape-memory-alloy wire that bends a Fin (thesis 4.5.2, appendix C.1).

A wire at full power for longer than its limit burns, so it carries limits
of its own (which may only tighten its board's ceilings, E313), is driven
only through an ``sma_controller`` (E305), by nodes no faster than its
``min_period`` (E304), and its board holds its port to its limits whatever
the host sends (docs/firmware.md, "SMA limits").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from sculptor.devices.base import BoardLimits, DeviceKind, Problem, Property
from sculptor.safety.ceilings import BOUNDS, ms


@dataclass(frozen=True)
class SmaLimits:
    """An SMA wire's declared limits in the runtime graph (seconds; ``max_level`` 0..1)."""

    max_on_time: float
    cooldown: float
    max_level: float
    min_period: float


MAX_ON_TIME = Property(
    "max_on_time", "time", 2.0, "longest time at full power before the wire must cool (facts: full-power SMA must not "
    "stay on more than about 2 s); at most the board's `sma_max_on`; a board counts whole milliseconds",
    lo=0.001)
COOLDOWN = Property(
    "cooldown", "time", 10.0, "rest after a full-power activation (facts: cooling takes about 10 s); per second on at "
    "least the board's `sma_cooldown` per `sma_max_on`; at most an hour", lo=0, hi=3600)
MAX_LEVEL = Property("max_level", "level", 1.0, "the highest level that may be held continuously", lo=0, hi=1,
                     lo_open=True)
MIN_PERIOD = Property("min_period", "time", 2.0, "the shortest loop period of a node driving this wire", lo=0,
                      lo_open=True)
PROPERTIES = (MAX_ON_TIME, COOLDOWN, MAX_LEVEL, MIN_PERIOD)
"""The wire's own options; the SMA controller's limiter and the simulated wire read the same rows."""


def within_ceilings(name: str, o: Mapping[str, Any], board: BoardLimits) -> list[Problem]:
    """The wire's limits may only tighten its board's ceilings (E313): the board would cut it anyway."""
    ceilings = board.ceilings
    if ceilings is None:
        return []
    max_on_ms = ms(o["max_on_time"])
    looser = ceilings.looser(max_on_ms, ms(o["cooldown"]))
    if looser == "max_on_ms":
        return [Problem(
            "E313", f"SMA wire {name} may stay on {o['max_on_time']:g} s, longer than board {board.name}'s ceiling "
                    f"sma_max_on = {ceilings.max_on_ms / 1000:g} s; the board would cut it there.",
            f"Shorten max_on_time to at most {ceilings.max_on_ms / 1000:g} s, or raise the board's sma_max_on "
            f"(at most {BOUNDS['max_on_ms'][1] / 1000:g} s) if the wire is rated for it.", "max_on_time")]
    if looser == "min_cool_ms":
        need = -(-ceilings.min_cool_ms * max_on_ms // ceilings.max_on_ms) / 1000  # whole ms, rounded up
        return [Problem(
            "E313", f"SMA wire {name} cools {o['cooldown']:g} s after {o['max_on_time']:g} s on, less than board "
                    f"{board.name}'s ceiling allows: sma_cooldown = {ceilings.min_cool_ms / 1000:g} s per "
                    f"sma_max_on = {ceilings.max_on_ms / 1000:g} s, so at least {need:g} s.",
            f"Make cooldown at least {need:g} s.", "cooldown")]
    return []


KIND = DeviceKind(
    name="sma_wire",
    title="SMA wire",
    direction="output",
    meaning="a shape-memory-alloy wire that bends a Fin (thesis 4.5.2, C.1); 0..1 level, with limits of its own",
    units="level",
    default_range=(0.0, 1.0),
    board_kind="sma",
    port_class="pwm",
    sim_role="wire",
    sim_front=True,
    properties=PROPERTIES,
    driver="sma_controller",
    direct=False,
    big=True,
    checks=(within_ceilings,),
    lowered=lambda o: {"sma": SmaLimits(o["max_on_time"], o["cooldown"], o["max_level"], o["min_period"])},
    min_node_period=lambda o: o["min_period"],
)
