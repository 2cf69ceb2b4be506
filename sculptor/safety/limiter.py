"""The board's SMA limiter over numpy arrays: the twin of firmware/core/sma_limiter.cpp.

The simulator steps it at every exchange, with the board's clock in whole
milliseconds and the levels as the 12-bit values a WRITE carries, so a
simulated sculpture is limited as its boards limit the real one: the same
integers, the same saturation, the same rounding, for any sequence of steps.
A replay tool built from the C++ source (``fw-limiter``) checks the two
against each other on shared and random sequences
(tests/firmware/test_limiter_twin.py).

The board steps its limiter on every pass of its loop (about every
millisecond), the simulator at every exchange. Both cut an on-period at the
step before the one that would overrun a limit, so the simulator's cut can
come up to one I/O period earlier than the board's, never later.

Each port keeps its own clock reading, so any subset of ports can be
stepped (one board's, at its exchange). A step counts the whole gap since a
port's previous one exactly, but it also judges the value asked for over
that gap (the look-ahead to the next step): a port left unstepped while off
would have its first request after a long rest charged for the whole rest
and refused, which the board (stepped every loop) never does. So every port
is stepped at every exchange (sculptor/backends/sim/board_limits.py).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sculptor.safety.ceilings import FULL, WINDOW_BUCKETS, Ceilings

SLOTS = WINDOW_BUCKETS + 1
MAX_STEP_MS = 65535
U32 = (1 << 32) - 1


class SmaLimiterBank:
    """Limiters of many ports; each port has its own limits and its own clock reading.

    Parameters
    ----------
    limits : sequence of Ceilings
        The effective limits of each port (its host's tightened ones; the window its board's).
    now_ms : int
        The board clock at the start.
    hold_ms : sequence of int
        How long each port is held off from the start (a board's boot hold; 0 for cold wires).
    """

    def __init__(self, limits: Sequence[Ceilings], now_ms: int, hold_ms: Sequence[int]) -> None:
        n = len(limits)

        def ints(values) -> np.ndarray:
            return np.array(values, dtype=np.int64).reshape(n)

        self.max_on_ms = ints([c.max_on_ms for c in limits])
        self.min_cool_ms = ints([c.min_cool_ms for c in limits])
        self.span = np.maximum(ints([-(-c.window_ms // WINDOW_BUCKETS) for c in limits]), 1)
        # The on-period's heat and the window's heat live in one block, so both grow in one call.
        self.budgets = np.stack([ints([c.max_on_ms * FULL for c in limits]),
                                 ints([c.duty_permille * c.window_ms * FULL // 1000 for c in limits])])
        self.heat = np.zeros((2, n), dtype=np.int64)
        self.episode, self.window = self.heat  # views: value x ms of the on-period, sum of the window's slots
        self.last = np.full(n, now_ms & U32, dtype=np.int64)
        self.driven = np.zeros(n, dtype=np.int64)
        self.peak = np.zeros(n, dtype=np.int64)  # the highest value charged for each port's running millisecond
        self.cool_left = ints(hold_ms)
        self.slot = np.zeros((n, SLOTS), dtype=np.int64)
        self.age = np.zeros(n, dtype=np.int64)
        self.current = np.zeros(n, dtype=np.int64)
        self.limited = np.zeros(n, dtype=bool)
        self.hits = np.zeros(n, dtype=np.int64)
        self._all = np.arange(n)
        # While every port is stepped together and all windows have one span, the clock reading,
        # the span's age and the running slot are one number each: kept as Python ints until
        # a step of some ports only (:meth:`_split`) writes them into the arrays above.
        self._together = n > 0 and bool((self.span == self.span[0]).all())
        self._clock, self._age, self._current = now_ms & U32, 0, 0
        self._span = int(self.span[0]) if n else 1
        self._cooling = bool(np.any(self.cool_left))  # some port owes a cool-down
        self._limiting = False  # some port was limited at its last step
        self._scratch(n)

    def __len__(self) -> int:
        return len(self.driven)

    def _scratch(self, n: int) -> None:
        """Scratch arrays, so a step allocates only the values it returns."""
        self._row, self._rise = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        self._sum, self._fits = np.zeros((2, n), dtype=np.int64), np.zeros((2, n), dtype=bool)
        self._ok = np.zeros(n, dtype=bool)

    def _split(self) -> None:
        """From now on ports may be stepped apart: each keeps its own clock, age and running slot."""
        if self._together:
            self.last[:], self.age[:], self.current[:] = self._clock, self._age, self._current
            self._together = False

    def step(self, requested: np.ndarray, now_ms: int, rows: np.ndarray | None = None) -> np.ndarray:
        """The values (0..4095) of ports ``rows`` (default: all) from ``now_ms`` until their next step.

        Invariant used throughout: a port driven since its last step has no
        cool-down left (it was allowed), so the cool-down counts down by the
        whole gap and saturates at 0 for every port, exactly as the C++ counts
        it down only while off.
        """
        if rows is None and self._together:
            return self._step_together(np.asarray(requested, dtype=np.int64), now_ms)
        self._split()
        if rows is None:
            return self._step(np.asarray(requested, dtype=np.int64), now_ms)
        part = _Part(self, rows)
        allowed = part._step(np.asarray(requested, dtype=np.int64), now_ms)
        part.store()
        return allowed

    def last_slot(self) -> np.ndarray | int:
        """The running slot of every port (one number while all are stepped together)."""
        return self._current if self._together else self.current

    def _step(self, req: np.ndarray, now_ms: int) -> np.ndarray:
        dt = np.minimum((now_ms - self.last) & U32, MAX_STEP_MS)
        self.last[:] = now_ms & U32
        self._account(dt)
        self._cooling = self._limiting = True  # a part knows nothing of the whole: count every time
        return self._decide(req, np.maximum(dt, 1))

    def _step_together(self, req: np.ndarray, now_ms: int) -> np.ndarray:
        """:meth:`_step` with one clock, age and running slot for every port: the same integers, fewer calls.

        The firmware saturates its sums at 2**32 - 1; here they cannot get
        there: a step adds at most 4095 x 65536 (< 2**28) to sums that a
        step is only allowed below budgets of at most 65535 x 4095, so no
        sum exceeds 2**29 and no minimum is taken. The cool-down is counted
        down only while some port is cooling.
        """
        dt = min((now_ms - self._clock) & U32, MAX_STEP_MS)
        self._clock = now_ms & U32
        turns, self._age = divmod(self._age + dt, self._span)
        if turns >= SLOTS:
            self.slot[:] = 0
            self.window[:] = 0
            self._current = (self._current + turns) % SLOTS
        for _ in range(turns if turns < SLOTS else 0):
            self._current = (self._current + 1) % SLOTS
            self.window -= self.slot[:, self._current]
            self.slot[:, self._current] = 0
        if dt:
            heat = np.multiply(self.driven, dt, out=self._row)
            column = self.slot[:, self._current]
            np.add(column, heat, out=column)
            np.add(self.heat, heat, out=self.heat)
            np.copyto(self.peak, self.driven)
            if self._cooling:
                np.maximum(self.cool_left - dt, 0, out=self.cool_left)
                self._cooling = bool(np.count_nonzero(self.cool_left))
        return self._decide(req, max(dt, 1))

    def _decide(self, req: np.ndarray, gap: np.ndarray | int) -> np.ndarray:
        """The values allowed until the next step; the charge of the current millisecond at its highest
        value; the cool-down owed by every on-period that ends."""
        raised = np.subtract(req, self.peak, out=self._rise)
        np.maximum(raised, 0, out=raised)
        step = np.multiply(req, gap, out=self._row)
        np.add(step, raised, out=step)
        fits = np.less_equal(np.add(self.heat, step, out=self._sum), self.budgets, out=self._fits)
        ok = np.logical_and(fits[0], fits[1], out=self._ok)
        if self._cooling:
            ok &= self.cool_left == 0
        allowed = req * ok
        up = np.multiply(raised, ok, out=raised)  # allowed is req or 0: the raise, where allowed
        if np.count_nonzero(up):
            self.heat += up  # the on-period and the window
            self.slot[self._all, self.last_slot()] += up
            np.maximum(self.peak, allowed, out=self.peak)
        ends = np.logical_and(self.driven, allowed == 0)
        if np.count_nonzero(ends):  # the on-period ends within this millisecond: its rest counts from the next one
            per = self.max_on_ms[ends] * FULL
            owed = np.minimum(-(-self.episode[ends] * self.min_cool_ms[ends] // per) + 1, U32)
            self.cool_left[ends] = np.maximum(self.cool_left[ends], owed)
            self.episode[ends] = 0
            self._cooling = True
        limited = allowed < req
        if self._limiting or np.count_nonzero(limited):
            self.hits += limited > self.limited
            self.limited = limited
            self._limiting = bool(np.count_nonzero(limited))
        self.driven = allowed
        return allowed

    def _account(self, dt: np.ndarray) -> None:
        """The milliseconds since each port's previous step at the value it drove, into its running span."""
        self.age += dt
        turns = self.age // self.span
        if np.count_nonzero(turns):
            self.age %= self.span
            full = turns >= SLOTS
            if np.count_nonzero(full):
                self.slot[full] = 0
                self.window[full] = 0
                self.current[full] = (self.current[full] + turns[full]) % SLOTS
            for k in range(1, int(np.max(np.where(full, 0, turns))) + 1):
                at = np.flatnonzero((turns >= k) & ~full)
                self.current[at] = (self.current[at] + 1) % SLOTS
                self.window[at] -= self.slot[at, self.current[at]]
                self.slot[at, self.current[at]] = 0
        heat = self.driven * dt
        cur = (self._all, self.current)
        self.slot[cur] = np.minimum(self.slot[cur] + heat, U32)
        np.minimum(self.heat + heat, U32, out=self.heat)
        self.peak = np.where(dt > 0, self.driven, self.peak)
        np.maximum(self.cool_left - dt, 0, out=self.cool_left)


class _Part(SmaLimiterBank):
    """Some ports of a bank as a bank of their own for one step, written back by :meth:`store`."""

    _FIELDS = ("max_on_ms", "min_cool_ms", "span", "last", "driven", "peak", "cool_left", "slot", "age", "current",
               "limited", "hits")

    def __init__(self, bank: SmaLimiterBank, rows: np.ndarray) -> None:  # noqa: D107 - a view, not a new bank
        self._bank, self._rows = bank, rows
        for name in self._FIELDS:
            setattr(self, name, getattr(bank, name)[rows])
        self.budgets = bank.budgets[:, rows]
        self.heat = bank.heat[:, rows]
        self.episode, self.window = self.heat
        self._all = np.arange(len(rows))
        self._together = False
        self._scratch(len(rows))

    def store(self) -> None:
        for name in self._FIELDS:
            getattr(self._bank, name)[self._rows] = getattr(self, name)
        self._bank.heat[:, self._rows] = self.heat
