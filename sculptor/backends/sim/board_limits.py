"""The boards' own SMA limits in the simulated sculpture.

A real board holds every port that may carry an SMA wire within its
ceilings whatever the host sends (docs/firmware.md, "SMA limits"); the
simulated boards do the same, with the firmware's arithmetic
(:class:`sculptor.safety.limiter.SmaLimiterBank`) on the board clock in
whole milliseconds and 12-bit values, so a simulation shows the cuts the real
sculpture will see. Each wire is limited by its declared on-time and
cool-down within its board's ceilings (the port configuration `sculptor run`
sends); the other outputs are free, as in the layout `sculptor layout write`
gives the board. The simulated wires start cold: no hold as after a reset.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sculptor.backends.sim.sculpture import SimDevice, SimSculpture
from sculptor.contracts.events import Event
from sculptor.safety.ceilings import FULL
from sculptor.safety.limiter import SmaLimiterBank


class BoardLimits:
    """The limiter of every SMA wire, over the physics' wire levels (updated in place).

    Parameters
    ----------
    sculpture : SimSculpture
        For the boards' ceilings.
    wires : sequence of SimDevice
        The SMA wires, in the order of ``levels``.
    levels : numpy.ndarray
        The physics' wire levels 0..1 (at least one per wire).
    """

    def __init__(self, sculpture: SimSculpture, wires: Sequence[SimDevice], levels: np.ndarray) -> None:
        limits = [sculpture.board_ceilings(w.board).for_wire(w.sma.max_on_time, w.sma.cooldown) if w.sma
                  else sculpture.board_ceilings(w.board) for w in wires]
        self.bank = SmaLimiterBank(limits, 0, [0] * len(wires))
        self.levels = levels
        self._all = np.arange(len(wires))  # the wires' slots of levels (a phantom may follow)
        boards = [w.board for w in wires]
        self._rows = {b: np.array([i for i, w in enumerate(boards) if w == b], dtype=np.intp) for b in dict.fromkeys(boards)}
        self._limited = dict.fromkeys(self._rows, False)
        self._any_limited = False
        self._scaled = np.zeros(len(wires))

    def apply(self, board: str | None, t: float, events: list[Event]) -> None:
        """Step the limiters of ``board``'s wires (None: every board's) at run time ``t``.

        A wire a limit holds off gets level 0; an event ``board`` with
        ``condition = limited`` marks a board starting to limit, as the
        hardware backend reports its boards' ``limited`` flag.
        """
        if not len(self._all) or (board is not None and board not in self._rows):
            return  # no SMA wire (on this board): nothing to limit
        rows = None if board is None else self._rows[board]
        bank = self.bank
        levels = self.levels[: len(self._all)] if rows is None else self.levels[rows]
        requested = np.rint(np.multiply(levels, FULL, out=self._scaled[: len(levels)])).astype(np.int64)  # 0..1 already
        # Every exchange steps the limiter, idle wires too: a step judges the value asked for over the
        # gap since the previous step, so after skipped idle exchanges the first request would be
        # charged for the whole idle time and refused, as the firmware (stepped every loop) never does.
        allowed = bank.step(requested, int(t * 1000 + 1e-6), rows)
        levels *= allowed > 0
        if rows is not None:
            self.levels[rows] = levels
        limited = bank.limited
        if not (self._any_limited or np.count_nonzero(limited)):
            return
        for name, own in (self._rows.items() if board is None else ((board, rows),)):
            now = bool(np.count_nonzero(limited[own]))
            if now and not self._limited[name]:
                events.append(Event(t, "board", name, {"condition": "limited"}))
            self._limited[name] = now
        self._any_limited = any(self._limited.values())
