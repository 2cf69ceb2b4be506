"""Clocks the scheduler waits on: virtual for simulation, wall for hardware.

Time is kept in integer nanoseconds from the start of the run, so deadlines
computed as ``phase + k * period`` are exact, ties between rates are exact
(a 0.1 s I/O cycle and a 0.5 s node meet at 1.5 s; 0.1 added up 15 times is
1.5000000000000002) and a simulated day never drifts.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

NS = 1_000_000_000


def to_ns(seconds: float) -> int:
    """Seconds -> integer nanoseconds (rounded, so 0.1 s is exactly 100 ms)."""
    return round(seconds * NS)


class Clock(Protocol):
    """What the scheduler needs from a clock."""

    def start(self) -> None:
        """Mark run time zero."""

    def wait_until(self, t_ns: int) -> int:
        """Return when run time ``t_ns`` has come; the result is the lateness in ns."""


class VirtualClock:
    """Simulated time: waiting is free, so a run goes as fast as the machine allows.

    Nothing here reads the machine's clock, so a seeded run is bit-for-bit
    reproducible.
    """

    def __init__(self) -> None:
        self.now_ns = 0

    def start(self) -> None:
        self.now_ns = 0

    def wait_until(self, t_ns: int) -> int:
        self.now_ns = max(self.now_ns, t_ns)
        return 0


@dataclass
class WallClock:
    """Real time, optionally scaled (``speed=2`` runs twice as fast as real time).

    Every deadline is measured from the start of the run, never from the
    previous wake-up, so sleeping late once does not shift the schedule.

    Parameters
    ----------
    speed : float
        Simulated seconds per wall second (1 = real time).
    """

    speed: float = 1.0
    _t0: int = 0

    def __post_init__(self) -> None:
        if not self.speed > 0:
            raise ValueError(f"clock speed must be positive, got {self.speed}")

    def start(self) -> None:
        self._t0 = time.perf_counter_ns()

    def wall_target(self, t_ns: int) -> int:
        """perf_counter_ns value at which run time ``t_ns`` falls."""
        return self._t0 + round(t_ns / self.speed)

    def wait_until(self, t_ns: int) -> int:
        target = self.wall_target(t_ns)
        now = time.perf_counter_ns()
        while now < target:
            time.sleep((target - now) / NS)
            now = time.perf_counter_ns()
        return round((now - target) * self.speed)
