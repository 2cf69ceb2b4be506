"""The runtime's own SMA limit: the depth of safety between the drivers and the firmware.

Whatever a node, a driver or a bug asks for, no SMA wire leaves the host
above its declared ``max_level``: the highest level the wire may hold
continuously (x_c of thesis eq. C.13b), at which the modelled wire settles
at its limit and never beyond it, however long it is held. The SMA
controller clamps there too and the firmware enforces on-time and duty
limits on the board; this clamp does not rely on either.
"""

from __future__ import annotations

import numpy as np


class SmaGuard:
    """Clamp the level slots of every SMA wire to its ``max_level``.

    Parameters
    ----------
    index : ndarray of int
        Slots of the SMA wires in the level vector.
    max_level : ndarray
        Per-wire continuous limit from the graph's :class:`~sculptor.graph.SmaLimits`.
    """

    def __init__(self, index: np.ndarray, max_level: np.ndarray):
        if ((max_level < 0) | (max_level > 1)).any():
            raise ValueError("SMA max_level must lie in [0, 1]")
        self.index = index
        self.max_level = max_level
        self.limit_hits = 0
        self._over = np.zeros(len(index), dtype=bool)

    def apply(self, levels: np.ndarray) -> None:
        """Clamp the SMA slots of ``levels`` in place, counting the clamps."""
        if not len(self.index):
            return
        x = levels[self.index]
        over = _greater(x, self.max_level, self._over)
        if _any(over):
            self.limit_hits += int(over.sum())
            levels[self.index] = np.minimum(x, self.max_level)


_any, _greater = np.logical_or.reduce, np.greater  # without ndarray.any's Python wrapper
