"""One I/O cycle: drivers step, safety clamps, one exchange per board, samples into the averages.

Input channels an ``average`` driver reads are replaced by their sliding
mean over the driver's ``window`` of I/O samples before anything reads
them; nodes then average over their own period on top (docs/runtime.md).

This is the thesis' Messenger: all of a board's outputs go out and all of
its inputs come back in one exchange, once per cycle, at a rate faster than
any node's period (see :func:`io_period_for`).
"""

from __future__ import annotations

import operator
from collections.abc import Callable

import numpy as np

from sculptor.contracts.backend import Backend, BatchExchange
from sculptor.contracts.events import Event
from sculptor.contracts.iorate import IO_RATES, exchanges_needed
from sculptor.devices.drivers import AVERAGE
from sculptor.drivers import WRITER_BANKS, AverageBank
from sculptor.graph import Graph
from sculptor.runtime.plan import Plan
from sculptor.runtime.safety import SmaGuard

def io_period_for(graph: Graph) -> float:
    """The I/O period: every node gets its declared ``samples`` per period, all after its action applied.

    The slowest rate of :data:`IO_RATES` at or above ``max((samples + 1) /
    period)``. A reading lags one exchange (inputs are sampled before that
    exchange's outputs apply, on the boards and in the sim), so the exchange
    that carries a node's new action cannot show its effect; the node skips
    that sample (:meth:`RateGroup.sample`) and needs ``samples`` more, i.e.
    at least two exchanges per tick. A cycle of whole nanoseconds that
    divides one second meets the node deadlines exactly, so I/O goes first
    at a node's tick (test bed: Light 15 + 1 samples per 1 s, so 16 Hz;
    docs/runtime.md "I/O cycle").
    """
    need = max((exchanges_needed(n.samples, n.period) for n in graph.nodes), default=1.0)
    return 1.0 / next((r for r in IO_RATES if r >= need - 1e-9), IO_RATES[-1])


class _Bank:
    """A driver bank and the level slots it reads targets from and writes levels to."""

    def __init__(self, bank: LedDriverBank | SmaControllerBank, index: np.ndarray):
        self.bank = bank
        self.index = index

    def step(self, targets: np.ndarray, levels: np.ndarray, dt: float) -> None:
        levels[self.index] = self.bank.step(targets[self.index], dt)


class IoCycle:
    """Everything an I/O cycle touches, with the vectors allocated once."""

    def __init__(self, plan: Plan, backend: Backend, values: np.ndarray, period: float):
        self.plan = plan
        self.backend = backend
        self.values = values
        self.period = period
        n = len(plan.levels)
        self.targets = np.zeros(n)
        self.levels = np.zeros(n)
        self.banks, driven = _banks(plan)
        self.direct = np.array(sorted(set(range(n)) - driven), dtype=np.intp)
        self.guard = SmaGuard(plan.sma_index, plan.sma_max_level)
        self.on_sample: list[Callable[[], None]] = []
        self.on_event: Callable[[Event], None] | None = None
        self.stale: set[str] = set()
        self.cycles = 0
        self._read = [_reader(b.inputs) for b in plan.boards]
        self._batch: BatchExchange | None = None
        self.averages = _averages(plan)

    def __call__(self, t: float) -> None:
        """One cycle at run time ``t``."""
        levels, targets = self.levels, self.targets
        if self.cycles:
            dt = self.period
            for bank in self.banks:
                bank.step(targets, levels, dt)
            if self.direct.size:
                levels[self.direct] = np.minimum(np.maximum(targets[self.direct], 0.0), 1.0)
            self.guard.apply(levels)
        self.cycles += 1
        if self._batch is not None:
            self._exchange_all(t)
        else:
            self._exchange_each(t)
        values = self.values
        for bank, index in self.averages:
            bank.add(values[index])
            values[index] = bank.value()
        for sample in self.on_sample:
            sample()

    def bind(self) -> None:
        """Exchange every board in one call when the backend offers it (after ``backend.start``)."""
        batch = getattr(self.backend, "batch_exchange", None)
        if batch is None:
            return
        boards = self.plan.boards
        none = np.zeros(0, dtype=np.intp)
        self._out_index = np.concatenate([none, *(b.output_index for b in boards)])
        self._in_index = np.concatenate([none, *(b.input_index for b in boards)])
        # the usual plan lists every level and the inputs first, in slot order: a copy, no gather or scatter
        self._out_all = _is_prefix(self._out_index, len(self.levels))
        self._in_slice = slice(0, len(self._in_index)) if _is_prefix(self._in_index, len(self._in_index)) else None
        self._batch = batch([c for b in boards for c in b.outputs], [c for b in boards for c in b.inputs])

    def _exchange_all(self, t: float) -> None:
        levels = self.levels.copy() if self._out_all else self.levels[self._out_index]
        reading = self._batch(levels, t)
        if self._in_slice is not None:
            self.values[self._in_slice] = reading.values
        else:
            self.values[self._in_index] = reading.values
        if reading.stale != self.stale:
            self.stale = set(reading.stale)
        self._report(reading.events)

    def _exchange_each(self, t: float) -> None:
        levels, values, exchange = self.levels, self.values, self.backend.exchange
        for board, read in zip(self.plan.boards, self._read):
            reading = exchange(board.name, dict(zip(board.outputs, levels[board.output_index].tolist())), t)
            try:
                values[board.input_index] = read(reading.values)
            except KeyError as exc:
                raise RuntimeError(
                    f"backend {type(self.backend).__name__} returned no reading for channel {exc.args[0]!r} "
                    f"of board {board.name!r}"
                ) from None
            if reading.stale != (board.name in self.stale):
                (self.stale.add if reading.stale else self.stale.discard)(board.name)
            self._report(reading.events)

    def _report(self, events: list[Event]) -> None:
        if events and self.on_event is not None:
            for event in events:
                self.on_event(event)

    def outputs(self) -> dict[str, float]:
        """Current output level of every actuator channel."""
        return dict(zip(self.plan.levels, self.levels.tolist()))


def _banks(plan: Plan) -> tuple[list[_Bank], set[int]]:
    """One vectorised bank per driver kind over the channels that kind drives."""
    graph = plan.graph
    slot = {name: i for i, name in enumerate(plan.levels)}
    device = {d.name: d for d in graph.devices}
    channel = {c.name: c for c in graph.channels}
    banks = []
    for kind, bank in WRITER_BANKS.items():
        drivers = [d for d in graph.drivers if d.kind == kind]
        if drivers:
            targets = [device[channel[d.channel].device] for d in drivers]
            banks.append(_Bank(bank.from_graph(drivers, targets), _slots(drivers, slot)))
    driven = {int(i) for b in banks for i in b.index}
    return banks, driven


def _averages(plan: Plan) -> list[tuple[AverageBank, np.ndarray]]:
    """One sliding-mean bank per window length over the input channels an ``average`` driver reads."""
    slot = {name: i for i, name in enumerate(plan.values)}
    by_window: dict[int, list[int]] = {}
    for d in plan.graph.drivers:
        if d.kind == AVERAGE.name:
            by_window.setdefault(int(d.params["window"]), []).append(slot[d.channel])
    return [(AverageBank(len(ix), w), np.array(ix, dtype=np.intp)) for w, ix in by_window.items()]


def _reader(names: tuple[str, ...]) -> Callable[[dict], tuple]:
    """A C-level getter of a board's readings in slot order (one call per board and cycle)."""
    if not names:
        return lambda values: ()
    get = operator.itemgetter(*names)
    return get if len(names) > 1 else (lambda values: (get(values),))


def _is_prefix(index: np.ndarray, n: int) -> bool:
    """True when ``index`` is exactly 0, 1, ..., n - 1."""
    return len(index) == n and bool((index == np.arange(n)).all())


def _slots(drivers: list, slot: dict[str, int]) -> np.ndarray:
    return np.array([slot[d.channel] for d in drivers], dtype=np.intp)
