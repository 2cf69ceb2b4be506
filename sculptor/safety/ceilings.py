"""The board's SMA ceilings: limits no host can loosen (docs/firmware.md, "SMA limits").

This module is the one home of these numbers. The firmware's
``firmware/core/ceilings.h`` is generated from it
(``python -m sculptor.safety.ceilings > firmware/core/ceilings.h``; a test
fails when the two differ), the compiler checks every declared SMA wire
against its board's ceilings, the simulator applies them with the board's
arithmetic (:mod:`sculptor.safety.limiter`) and ``sculptor layout write``
stores them on a board.

Every output port a board's layout does not mark free is *limited*: an SMA
wire may be on it, so it is driven only within

- ``max_on_ms``: the longest on-period, in full-power-equivalent
  milliseconds (a wire held at a quarter of full power lasts four times as
  long);
- ``min_cool_ms``: the rest after an on-period of ``max_on_ms`` at full power;
  an on-period that put in less heat rests proportionally less, rounded up
  (so the cool-down ratio ``min_cool_ms / max_on_ms`` is the ceiling);
- ``duty_permille`` of any ``window_ms``: the full-power-equivalent on-time
  over any window of that length.

A host may only tighten them: a shorter on-time, a larger cool-down ratio, a
lower duty (the window is the layout's). After any reset a board holds every
limited port off for ``max(min_cool_ms, window_ms)`` (:meth:`Ceilings.boot_hold_ms`):
it cannot know how hot its wires were.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, fields

FULL = 4095
"""A WRITE value at full power: on-time is counted in units of value x ms."""

WINDOW_BUCKETS = 16
"""Completed spans of the duty window the limiter keeps (plus the running one)."""

MIN_COOL_RATIO = 2
"""A layout's cool-down is at least this many times its on-time."""


@dataclass(frozen=True)
class Ceilings:
    """One board's SMA ceilings, in milliseconds and permille (see the module docstring)."""

    max_on_ms: int
    min_cool_ms: int
    duty_permille: int
    window_ms: int

    def cool_ms(self, heat: int) -> int:
        """Rest owed after an on-period of ``heat`` value-milliseconds (rounded up, never 0 after heat)."""
        return -(-heat * self.min_cool_ms // (self.max_on_ms * FULL))

    @property
    def boot_hold_ms(self) -> int:
        """How long a limited port stays off after any reset."""
        return max(self.min_cool_ms, self.window_ms)

    def problems(self) -> list[str]:
        """What makes these ceilings impossible for a board: each a sentence naming the field."""
        out = []
        for f in fields(self):
            lo, hi, unit = BOUNDS[f.name]
            value = getattr(self, f.name)
            if not lo <= value <= hi:
                out.append(f"{f.name} = {value} {unit} is outside {lo}..{hi} {unit}")
        if self.min_cool_ms < MIN_COOL_RATIO * self.max_on_ms:
            out.append(f"min_cool_ms = {self.min_cool_ms} ms is less than {MIN_COOL_RATIO} x max_on_ms "
                       f"({MIN_COOL_RATIO * self.max_on_ms} ms)")
        return out

    def for_wire(self, max_on_time: float, cooldown: float) -> Ceilings:
        """The limits a board applies to an SMA wire declared with these on-time and cool-down (seconds).

        The wire's own, with the board's duty and window, never looser than
        the ceilings (the compiler refuses looser declarations, E313; a graph
        built without it still gets no more than the board allows).
        """
        max_on = min(ms(max_on_time), self.max_on_ms)
        cool = max(ms(cooldown), -(-self.min_cool_ms * max_on // self.max_on_ms))
        return Ceilings(max_on, cool, self.duty_permille, self.window_ms)

    def looser(self, max_on_ms: int, min_cool_ms: int, duty_permille: int | None = None) -> str | None:
        """The ceiling that limits (given in ms and permille) would loosen, or None when they only tighten.

        The cool-down is compared as a ratio to the on-time, exactly in integers.
        """
        if max_on_ms > self.max_on_ms:
            return "max_on_ms"
        if min_cool_ms * self.max_on_ms < self.min_cool_ms * max_on_ms:
            return "min_cool_ms"
        if duty_permille is not None and duty_permille > self.duty_permille:
            return "duty_permille"
        return None


DEFAULT_CEILINGS = Ceilings(max_on_ms=2000, min_cool_ms=8000, duty_permille=200, window_ms=20000)
"""A board's ceilings unless its layout says otherwise: the test bed's SMA wires
(original-system-facts.md: full power no longer than about 2 s, about 10 s to cool)."""

BOUNDS: dict[str, tuple[int, int, str]] = {
    "max_on_ms": (100, 5000, "ms"),
    "min_cool_ms": (1000, 60000, "ms"),
    "duty_permille": (10, 333, "permille"),
    "window_ms": (1000, 60000, "ms"),
}
"""What a layout may set its ceilings to (the firmware refuses anything else)."""

LANGUAGE_OPTIONS = {
    "max_on_ms": "sma_max_on",
    "min_cool_ms": "sma_cooldown",
    "duty_permille": "sma_duty",
    "window_ms": "sma_window",
}
"""The board options of a `.sculpt` file that declare each ceiling (docs/language.md, "Boards")."""


def header() -> str:
    """``firmware/core/ceilings.h``: the same numbers for the C++ core."""
    d = DEFAULT_CEILINGS
    lines = [
        "// Generated by `python -m sculptor.safety.ceilings > firmware/core/ceilings.h`; do not edit.",
        "// The board's SMA ceilings (docs/firmware.md, \"SMA limits\"); their one home is",
        "// sculptor/safety/ceilings.py, and tests/firmware/test_ceilings.py fails when this file differs.",
        "#pragma once",
        "#include <stdint.h>",
        "",
        "namespace sculptor {",
        "",
        f"constexpr uint32_t kFullValue = {FULL};",
        f"constexpr uint8_t kWindowBuckets = {WINDOW_BUCKETS};",
        f"constexpr uint32_t kMinCoolRatio = {MIN_COOL_RATIO};",
        "",
        "struct Bound {",
        "  uint32_t lo, hi;",
        "};",
    ]
    for name, (lo, hi, _) in BOUNDS.items():
        lines.append(f"constexpr Bound k{_camel(name)}Bound{{{lo}, {hi}}};")
    lines.append("")
    for f in fields(d):
        lines.append(f"constexpr uint32_t kDefault{_camel(f.name)} = {getattr(d, f.name)};")
    lines += ["", "}  // namespace sculptor", ""]
    return "\n".join(lines)


def _camel(name: str) -> str:
    return "".join(part.capitalize() for part in name.split("_"))


def ms(seconds: float) -> int:
    """Seconds as the whole milliseconds a board is configured with (at least 1)."""
    return max(1, math.floor(seconds * 1000 + 0.5))


def permille(fraction: float) -> int:
    """A fraction as the whole permille a board is configured with (rounded half up, like :func:`ms`)."""
    return math.floor(fraction * 1000 + 0.5)


if __name__ == "__main__":
    sys.stdout.write(header())
