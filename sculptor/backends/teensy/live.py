"""Run a compiled sculpture on its boards in real time: the library side of `sculptor run`.

The runtime's scheduler runs on a wall clock in short chunks; after each
chunk the caller gets a :class:`LiveState` (plain data) to show. However
the run ends (duration reached, Ctrl-C, a fatal error) every output is set
to its safe state before the boards are released.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from sculptor.backends.teensy.backend import TeensyBackend
from sculptor.backends.teensy.session import LinkHealth
from sculptor.graph import Graph
from sculptor.runtime.clock import NS, WallClock
from sculptor.runtime.nodes import Learner
from sculptor.contracts.sink import Sink
from sculptor.runtime.runtime import Runtime
from sculptor.runtime.simulate import RunSummary, SnapshotHandler, drive


@dataclass(frozen=True)
class NodeState:
    """One node as the live view shows it."""

    name: str
    engine: str
    output: float
    idle: bool
    ticks: int


@dataclass(frozen=True)
class BoardState:
    """One board's link as the live view shows it."""

    name: str
    connected: bool
    stale: bool
    exchanges: int
    misses: int
    losses: int
    rejected: int
    rtt_p50_ms: float
    rtt_p99_ms: float
    last_error: str


@dataclass(frozen=True)
class LiveState:
    """Everything the live view of a hardware run shows, after each chunk."""

    time: float
    duration: float | None
    nodes: tuple[NodeState, ...]
    outputs: dict[str, float]
    boards: tuple[BoardState, ...]
    mean_lateness_ms: float
    max_lateness_ms: float
    overruns: int
    events: int
    warnings: tuple[str, ...] = ()  # what the boards' layouts mean for the sculpture


def _board_state(name: str, health: LinkHealth, stale: bool) -> BoardState:
    return BoardState(
        name,
        health.connected,
        stale,
        health.exchanges,
        health.misses,
        health.losses,
        health.rejected,
        health.rtt_percentile(50) * 1000,
        health.rtt_percentile(99) * 1000,
        health.last_error,
    )


def live_state(rt: Runtime, backend: TeensyBackend, duration: float | None) -> LiveState:
    """A snapshot of a running sculpture for display."""
    levels = rt.io.outputs()
    nodes = tuple(
        NodeState(r.name, r.engine, levels.get(r.plan.node.output, 0.0), r.idle, r.ticks) for r in rt.runners
    )
    boards = tuple(_board_state(n, h, n in rt.io.stale) for n, h in backend.health().items())
    late = rt.scheduler.lateness
    return LiveState(
        rt.time, duration, nodes, levels, boards, late.mean_s * 1000, late.max_ns / NS * 1000, late.overruns, rt.events,
        tuple(backend.warnings()),
    )


def run_on_boards(
    graph: Graph,
    backend: TeensyBackend,
    *,
    duration: float | None = None,
    seed: int = 0,
    engine: str | None = None,
    sink: Sink | None = None,
    learners: Mapping[str, Learner] | None = None,
    snapshot: SnapshotHandler | None = None,
    snapshot_every: float = 120.0,
    update: Callable[[LiveState], None] | None = None,
    chunk: float = 0.25,
) -> RunSummary:
    """Run ``graph`` on the boards in real time until ``duration`` (None: until Ctrl-C).

    ``learners`` continue CBLA engines of an earlier run; ``snapshot(t,
    states)`` receives rounds of engine states (the new engines' at the start,
    every engine's every ``snapshot_every`` seconds and at the end; see
    :func:`~sculptor.runtime.simulate.drive`), so a later run can resume (an exhibition
    restarted each morning keeps what it learnt). Returns the run's summary;
    ``interrupted`` is True when Ctrl-C ended it. A
    :class:`~sculptor.backends.teensy.errors.HardwareError` from connecting
    propagates, after the outputs of the boards already connected are safe
    and ``sink`` is closed.
    """
    try:
        rt = Runtime(graph, backend, seed=seed, sink=sink, engine=engine, learners=learners)
    except BaseException:
        if sink is not None:
            sink.close()
        raise
    def show(t: float, wall: float) -> None:
        if update is not None:
            update(live_state(rt, backend, duration))

    return drive(rt, WallClock(1.0), duration, chunk, show, snapshot, snapshot_every)
