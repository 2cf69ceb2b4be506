"""Run a compiled sculpture for a while and say what happened: the library side of `sculptor simulate`.

:func:`simulate` chooses the clock from ``speed``, applies a scenario's
duration and engine switches, runs in short chunks so a caller can show
progress, and always ends with the outputs in their safe state and the
backend and sink closed, also on Ctrl-C.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from sculptor.contracts.backend import Backend
from sculptor.contracts.events import Event
from sculptor.contracts.sink import Sink
from sculptor.contracts.switching import ENGINES, Switch, scope
from sculptor.graph import Graph
from sculptor.runtime.clock import NS, Clock, VirtualClock, WallClock
from sculptor.runtime.interrupts import stop_between_tasks
from sculptor.runtime.nodes import Learner
from sculptor.runtime.runtime import Runtime

#: ``handler(t, states)``: one snapshot round, every state taken at run time ``t``; ``states`` yields
#: ``(node, meta, arrays)`` as it is iterated (``Recorder.snapshot_round``, which stores a round all or nothing).
SnapshotHandler = Callable[[float, Iterator[tuple[str, dict, dict]]], None]

DEFAULT_DURATION = 900.0
"""Seconds simulated when neither the caller nor the scenario says (the thesis' 5.3 runs)."""
#: Wall seconds between periodic snapshot rounds of a simulation at least. Saving state every
#: 120 s of run time (the thesis' ~2 min) bounds what a crash loses in real time; a simulation far
#: faster than real time would otherwise save every engine many times a second (8 rounds, 29 MB,
#: in a 2 s test-bed run; 720 in a simulated day).
SNAPSHOT_WALL = 10.0

_SPEED = re.compile(r"^x?([0-9]*\.?[0-9]+)x?$")


class SpeedError(ValueError):
    """A ``--speed`` value that is not max, realtime or xN."""


def parse_speed(speed: str | float | None) -> float | None:
    """``"max"`` -> None (virtual clock); ``"realtime"`` -> 1.0; ``"x10"`` -> 10.0."""
    if speed is None or speed == "max":
        return None
    if speed == "realtime":
        return 1.0
    if isinstance(speed, (int, float)):
        value = float(speed)
    else:
        m = _SPEED.match(speed.strip().lower())
        if not m:
            raise SpeedError(f"speed {speed!r} is not understood; use max, realtime or xN (e.g. x10)")
        value = float(m.group(1))
    if value <= 0:
        raise SpeedError(f"speed {speed!r} must be faster than zero; use max, realtime or xN (e.g. x10)")
    return value


@dataclass
class Progress:
    """What a progress display needs, reported after every chunk."""

    time: float
    duration: float
    node_ticks: int
    wall_time: float
    active_nodes: int
    nodes: int

    @property
    def ticks_per_second(self) -> float:
        return self.node_ticks / self.wall_time if self.wall_time > 0 else 0.0


@dataclass
class RunSummary:
    """The end of a run, as data (the CLI renders it as a table)."""

    duration: float
    wall_time: float
    node_ticks: int
    io_cycles: int
    nodes: int
    boards: int
    active_nodes: int
    engines: dict[str, int]
    events: int
    overruns: int
    max_lateness: float
    sma_limit_hits: int
    io_period: float
    seed: int
    interrupted: bool = False

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.duration / self.wall_time if self.wall_time > 0 else float("inf")

    @property
    def ticks_per_second(self) -> float:
        """Node ticks per wall second."""
        return self.node_ticks / self.wall_time if self.wall_time > 0 else float("inf")


def run_length(graph: Graph, scenario: Any, duration: float | None, steps: int | None) -> float:
    """Seconds to run: ``duration``, else ``steps`` periods of the slowest node, else the scenario's, else 900 s."""
    if duration is None and steps is None and scenario is not None:
        duration, steps = getattr(scenario, "duration", None), getattr(scenario, "steps", None)
    if duration is not None:
        if duration <= 0:
            raise ValueError(f"duration must be positive, got {duration} s")
        return float(duration)
    if steps is not None:
        if steps <= 0:
            raise ValueError(f"steps must be a positive number of node ticks, got {steps}")
        return steps * max((n.period for n in graph.nodes), default=1.0)
    return DEFAULT_DURATION


def scenario_switches(scenario: Any) -> list[Switch]:
    """A sim scenario's engine switches (``target`` "all" is the whole sculpture)."""
    return [Switch(s.at, s.engine, scope(s.target)) for s in getattr(scenario, "switches", ())]


def scenario_marks(scenario: Any) -> list[Event]:
    """What a scenario does to the sculpture, as events the log keeps and the plots mark: a ``"trigger"``
    for each object placed in front of a sensor, a ``"visitor"`` for each visitor's walk (``until`` is None
    when a visitor with one waypoint stays), a ``"touch"`` for each Fin shaken."""
    marks = [Event(o.start, "trigger", o.sensor, {"until": o.end, "distance": o.distance})
             for o in getattr(scenario, "objects", ())]
    for i, v in enumerate(getattr(scenario, "visitors", ()), 1):
        near = [p.near for p in v.path if p.near is not None]
        until = v.path[-1].at if len(v.path) > 1 else None
        marks.append(Event(v.path[0].at, "visitor", v.name or f"visitor {i}", {"until": until, "near": near}))
    marks += [Event(t.start, "touch", t.unit, {"until": t.end}) for t in getattr(scenario, "touches", ())]
    return sorted(marks, key=lambda e: e.time)


def simulate(
    graph: Graph,
    backend: Backend,
    scenario: Any = None,
    *,
    duration: float | None = None,
    steps: int | None = None,
    seed: int = 0,
    engine: str | None = None,
    speed: str | float | None = "max",
    sink: Sink | None = None,
    learners: Mapping[str, Learner] | None = None,
    switches: Iterable[Switch] = (),
    progress: Callable[[Progress], None] | None = None,
    chunk: float | None = None,
    snapshot: SnapshotHandler | None = None,
    snapshot_every: float = 120.0,
    snapshot_wall: float = SNAPSHOT_WALL,
    **runtime_options: Any,
) -> RunSummary:
    """Run ``graph`` against ``backend`` (the simulated sculpture, as a rule) and summarise.

    Parameters
    ----------
    graph : Graph
        The compiled sculpture.
    backend : Backend
        The sculpture to run on, e.g. ``SimBackend(scenario)`` (sculptor.backends.sim),
        which acts out the scenario's visitors, objects and light.
    scenario : sculptor.backends.sim.Scenario, optional
        Its engine switches, trigger marks and default length apply to the run.
    duration, steps : optional
        Run length in seconds, or in ticks of the slowest node.
    seed : int
        Seeds engines and physics; same graph, scenario and seed give the same trace.
    engine : {"cbla", "prescribed", "hybrid"}, optional
        Start every node on this engine.
    learners : mapping, optional
        Node name -> CBLA engine to continue with (restored by ``--resume``).
    switches : iterable of Switch
        Engine switches in addition to the scenario's.
    speed : "max" | "realtime" | "xN"
        Virtual clock (as fast as possible) or wall clock at N times real time.
    sink : Sink, optional
        The recorder, a trace hash ...; closed at the end.
    progress : callable, optional
        Called with a :class:`Progress` after every ``chunk`` simulated seconds
        (default: 10 s on the virtual clock, about one wall second otherwise).
    snapshot : callable, optional
        ``snapshot(t, states)`` with one round of CBLA engine states
        (``(node, meta, arrays)``): the new engines' at the start, every
        engine's every ``snapshot_every`` seconds, but not again within
        ``snapshot_wall`` wall seconds, and once at the end (``--resume``
        continues from the newest); see :func:`drive`.

    Returns
    -------
    RunSummary
        ``interrupted`` is True when Ctrl-C ended the run early.
    """
    try:
        length = run_length(graph, scenario, duration, steps)
        scale = parse_speed(speed)
    except ValueError:
        if sink is not None:
            sink.close()
        raise
    clock: Clock = VirtualClock() if scale is None else WallClock(scale)
    if chunk is None:
        chunk = 10.0 if scale is None else scale
    try:
        rt = Runtime(
            graph,
            backend,
            seed=seed,
            sink=sink,
            engine=engine,
            switches=[*scenario_switches(scenario), *switches],
            marks=scenario_marks(scenario),
            learners=learners,
            **runtime_options,
        )
    except BaseException:
        if sink is not None:
            sink.close()
        raise
    def report(t: float, wall: float) -> None:
        if progress is not None:
            progress(Progress(t, length, rt.node_ticks(), wall, rt.active_nodes(), len(rt.runners)))

    return drive(rt, clock, length, chunk, report, snapshot, snapshot_every, snapshot_wall)


def drive(
    rt: Runtime,
    clock: Clock,
    length: float | None,
    chunk: float,
    after_chunk: Callable[[float, float], None] | None = None,
    snapshot: SnapshotHandler | None = None,
    snapshot_every: float = 120.0,
    snapshot_wall: float = SNAPSHOT_WALL,
) -> RunSummary:
    """Start ``rt``, run it on ``clock`` until ``length`` (None: until Ctrl-C), then close it.

    The one run loop of `simulate` and `sculptor run`: it runs in chunks of
    ``chunk`` seconds, calls ``after_chunk(t, wall_seconds)`` after each,
    hands ``snapshot`` a round of engine states: at the start every engine
    the run did not restore from a log (so a run killed at any moment can be
    resumed; a restored engine's state is in the log already), every
    engine's every ``snapshot_every`` seconds (skipping a round that comes
    within ``snapshot_wall`` wall seconds of the last) and once at the end
    (also after Ctrl-C), and always
    closes the runtime, which puts every output in its safe state. Ctrl-C
    stops the run between two tasks (:mod:`sculptor.runtime.interrupts`), so
    the summary counts exactly the ticks the sink was given.
    """
    interrupted = False
    wall0 = time.perf_counter()
    last_round = -math.inf

    def periodic_snapshot(t: float) -> None:
        nonlocal last_round
        now = time.perf_counter()
        if now - last_round >= snapshot_wall:
            last_round = now
            snapshot_engines(rt, snapshot, t)

    with stop_between_tasks(rt.stop) as interrupts:
        try:
            rt.start()
            if snapshot is not None:
                snapshot_engines(rt, snapshot, rt.time, new_only=True)
                rt.scheduler.add("snapshot", snapshot_every, periodic_snapshot, phase=snapshot_every, priority=2)
            clock.start()
            t = 0.0
            while (length is None or t < length) and not interrupts.requested:
                t = rt.run(t + chunk if length is None else min(t + chunk, length), clock)
                if rt.scheduler.stopped:
                    break
                if after_chunk is not None:
                    after_chunk(t, time.perf_counter() - wall0)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            interrupts.closing = True
            wall = time.perf_counter() - wall0
            try:
                if snapshot is not None and rt.started:
                    snapshot_engines(rt, snapshot, rt.time)
            finally:
                rt.close()
    return summarise(rt, wall, interrupted or interrupts.requested)


def snapshot_engines(rt: Runtime, handler: SnapshotHandler, t: float, *, new_only: bool = False) -> None:
    """Hand ``handler`` one round of CBLA engine states taken at ``t``: every engine's, or with
    ``new_only`` those the runtime did not restore from a log (no round when that leaves none).

    The states are made as the handler iterates them, so a round never holds every
    engine's arrays at once.
    """
    engines = [(name, e) for name, e in rt.engines().items() if not (new_only and name in rt.restored)]
    if engines:
        handler(t, ((name, *engine.get_state()) for name, engine in engines))


def summarise(rt: Runtime, wall: float, interrupted: bool = False) -> RunSummary:
    """A :class:`RunSummary` of a runtime that has run for ``wall`` seconds."""
    engines = dict.fromkeys(ENGINES, 0)
    for r in rt.runners:
        engines[r.engine] += 1
    done = rt.io.cycles * rt.io_period if interrupted else rt.time
    return RunSummary(
        duration=done,
        wall_time=wall,
        node_ticks=rt.node_ticks(),
        io_cycles=rt.io.cycles,
        nodes=len(rt.runners),
        boards=len(rt.plan.boards),
        active_nodes=rt.active_nodes(),
        engines=engines,
        events=rt.events,
        overruns=rt.scheduler.lateness.overruns,
        max_lateness=rt.scheduler.lateness.max_ns / NS,
        sma_limit_hits=rt.io.guard.limit_hits,
        io_period=rt.io_period,
        seed=rt.seed,
        interrupted=interrupted,
    )
