"""The runtime's own SMA limit: the depth of safety between the drivers and the firmware.

Whatever a node or driver asks for, a wire may run above its continuous
level ``max_level`` (the x_c of thesis eq. C.13) only from a budget of
``max_on_time`` seconds; the budget refills over ``cooldown`` seconds spent
at or below ``max_level``. An empty budget clamps the wire to ``max_level``
until it has refilled completely (hysteresis, so it cannot chatter). Holding
``max_level`` is safe indefinitely by (C.13b), so the wire never goes beyond
its limit however the levels above are produced.
"""

from __future__ import annotations

import numpy as np


class SmaGuard:
    """Vectorised budget limiter over the level slots of every SMA wire.

    Parameters
    ----------
    index : ndarray of int
        Slots of the SMA wires in the level vector.
    max_level, max_on_time, cooldown : ndarray
        Per-wire limits from the graph's :class:`~sculptor.graph.SmaLimits`.
    """

    def __init__(self, index: np.ndarray, max_level: np.ndarray, max_on_time: np.ndarray, cooldown: np.ndarray):
        if ((max_level < 0) | (max_level > 1)).any() or (max_on_time < 0).any() or (cooldown <= 0).any():
            raise ValueError("SMA limits need 0 <= max_level <= 1, max_on_time >= 0 and cooldown > 0")
        self.index = index
        self.max_level = max_level
        self.max_on_time = max_on_time
        self.refill = max_on_time / cooldown
        self.budget_ = max_on_time.copy()
        self.locked_ = np.zeros(len(index), dtype=bool)
        self.limit_hits = 0

    def apply(self, levels: np.ndarray, dt: float) -> None:
        """Clamp the SMA slots of ``levels`` in place for one step of ``dt`` seconds."""
        if not len(self.index):
            return
        x = levels[self.index]
        over = x > self.max_level
        allowed = ~self.locked_ & (self.budget_ >= dt)
        refused = over & ~allowed
        if refused.any():
            self.limit_hits += int((refused & ~self.locked_).sum())
            self.locked_ |= refused
            levels[self.index] = np.where(refused, self.max_level, x)
        used = over & allowed
        self.budget_ = np.where(used, self.budget_ - dt, np.minimum(self.budget_ + self.refill * dt, self.max_on_time))
        self.locked_ &= self.budget_ < self.max_on_time
