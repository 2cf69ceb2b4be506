"""A sculpture at run time: the graph's nodes, drivers and boards on one scheduler.

Embedding::

    rt = Runtime(graph, backend, seed=7, sink=recorder)
    rt.start()
    rt.run(until=60.0, clock=VirtualClock())   # or WallClock() on hardware
    rt.switch("prescribed", scope="c1")        # thesis 4.1, while running
    rt.run(until=120.0, clock=clock)
    rt.close()                                 # outputs safe, backend and sink closed
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from sculptor.contracts.backend import Backend
from sculptor.contracts.events import Event
from sculptor.contracts.sink import Sink
from sculptor.contracts.switching import EngineName, Switch, check_engine, scope_nodes
from sculptor.graph import Graph, Node
from sculptor.runtime.activity import Activities
from sculptor.runtime.clock import Clock
from sculptor.runtime.iocycle import IoCycle, io_period_for
from sculptor.runtime.nodes import Learner, NodeRunner, RateGroup, Reflexes, RuleEngine, Samples, ValueView, switch_event
from sculptor.runtime.plan import PlanError, plan as make_plan
from sculptor.runtime.scheduler import Scheduler, Task

IO_PRIORITY, ACTIVITY_PRIORITY, REFLEX_PRIORITY, NODE_PRIORITY = 0, 1, 2, 3


def node_seeds(seed: int, n: int) -> list[int]:
    """Independent per-node seeds from the run seed (numpy SeedSequence spawning)."""
    return [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(n)]


def cbla_engine(node: Node, seed: int) -> Learner:
    """The real CBLA engine of a node: ``CBLAEngine(n_sensors=..., **node.cbla)``."""
    from sculptor.cbla import CBLAEngine

    return CBLAEngine(n_sensors=len(node.sensors), n_actions=1, seed=seed, **node.cbla)


def check_cbla(nodes: Iterable[Node]) -> None:
    """Validate every node's CBLA parameters now, not at its first tick mid-run.

    Each distinct parameter set is checked once (a generated sculpture
    repeats a handful of them thousands of times).

    Raises
    ------
    PlanError
        Naming the node, the parameter and the fix.
    """
    from sculptor.cbla import ParameterError, validate_params

    seen: set[tuple[int, str]] = set()
    for node in nodes:
        if node.cbla is None:
            continue
        key = (len(node.sensors), repr(sorted(node.cbla.items())))
        if key in seen:
            continue
        try:
            validate_params(node.cbla, len(node.sensors), 1)
        except ParameterError as exc:
            raise PlanError(f"node {node.name!r}: {exc}; fix it in the node's cbla block") from None
        seen.add(key)


def prescribed_engine(node: Node, seed: int, activity: str | None) -> RuleEngine:
    """The real prescribed engine of a node; ``activity`` is its cluster's activity node."""
    from sculptor.prescribed import PrescribedEngine

    return PrescribedEngine(node.prescribed, seed, activity=activity, name=node.name)


def reflex_engine(node: Node, seed: int) -> RuleEngine | None:
    """A node's reflex for hybrid mode: its prescribed ``when`` rules alone (no ``otherwise``, no random
    activation: CBLA chooses everything else); None without rules or without a CBLA engine."""
    from sculptor.graph import Action, Prescribed
    from sculptor.prescribed import PrescribedEngine

    if node.cbla is None or node.prescribed is None or not node.prescribed.rules:
        return None
    return PrescribedEngine(Prescribed(node.prescribed.rules, Action("set", 0.0), None), seed,
                            name=f"{node.name} (reflex)")


class Runtime:
    """Runs a graph against a backend; single-threaded, deterministic on a virtual clock.

    Parameters
    ----------
    graph : Graph
        The compiled sculpture.
    backend : Backend
        The simulated sculpture or the boards.
    seed : int
        Seeds every engine (and the backend), so a simulation is reproducible.
    sink : Sink, optional
        Receives one TickRecord per node tick and every event.
    io_period : float, optional
        Seconds per I/O cycle; default :func:`io_period_for`.
    engine : {"cbla", "prescribed", "hybrid"}, optional
        Start every node that has it on this engine instead of its ``start_engine``.
    switches : iterable of Switch
        Engine switches at given run times (a scenario's).
    learners : mapping, optional
        Node name -> CBLA engine to use instead of a fresh one (``--resume``).
    marks : iterable of Event
        Events to record when run time reaches theirs (a scenario's triggers).
    """

    def __init__(
        self,
        graph: Graph,
        backend: Backend,
        *,
        seed: int = 0,
        sink: Sink | None = None,
        io_period: float | None = None,
        engine: str | None = None,
        switches: Iterable[Switch] = (),
        learners: Mapping[str, Learner] | None = None,
        marks: Iterable[Event] = (),
    ):
        self.graph, self.backend, self.seed, self.sink = graph, backend, seed, sink
        self.plan = make_plan(graph)
        self.io_period = io_period if io_period is not None else io_period_for(graph)
        slowest_fastest = min((n.period for n in graph.nodes), default=self.io_period)
        if not 0 < self.io_period <= slowest_fastest:
            raise ValueError(
                f"I/O period {self.io_period} s must be positive and no longer than the shortest node period "
                f"({slowest_fastest} s)"
            )
        self.values = np.zeros(len(self.plan.values))
        self.io = IoCycle(self.plan, backend, self.values, self.io_period)
        self.io.on_event = self._event
        self.activities = Activities(self.plan, self.values, self.io.levels)
        self.switches = sorted(switches, key=lambda s: s.time)
        self.marks = sorted(marks, key=lambda e: e.time)
        for s in self.switches:
            check_engine(s.engine)
            scope_nodes(graph, s.scope)
        check_cbla(n for n in graph.nodes if n.name not in (learners or {}))
        self.runners = self._runners(engine, learners or {})
        #: Nodes whose CBLA engine was handed in (restored from a log), not made new.
        self.restored = frozenset(learners or ())
        self.by_name = {r.name: r for r in self.runners}
        self.groups = self._groups()
        self.scheduler = Scheduler(on_overrun=self._overrun)
        self.events = 0
        self.started = False
        self.closed = False
        self.time = 0.0

    def _runners(self, engine: str | None, learners: Mapping[str, Learner]) -> list[NodeRunner]:
        seeds = node_seeds(self.seed, len(self.plan.nodes))
        activity = {c.name: c.activity for c in self.graph.clusters}
        wires = {d.name: d.sma for d in self.graph.devices if d.sma is not None}
        slots = set(self.plan.values)
        runners = []
        for np_, seed in zip(self.plan.nodes, seeds):
            node = np_.node
            cbla = learners.get(node.name) or (cbla_engine(node, seed) if node.cbla is not None else None)
            saved = getattr(learners.get(node.name), "n_sensors", len(node.sensors))
            if saved != len(node.sensors):
                raise PlanError(
                    f"the saved engine of node {node.name!r} learnt from {saved} sensors but the node now reads "
                    f"{len(node.sensors)}; resume with the links and profile of the saved run, or start afresh"
                )
            rules = prescribed_engine(node, seed, activity.get(node.cluster)) if node.prescribed is not None else None
            missing = [name for name in (rules.inputs if rules is not None else ()) if name not in slots]
            if missing:
                raise PlanError(
                    f"the prescribed rules of node {node.name!r} read {missing[0]!r}, which no device or node provides"
                )
            if cbla is None and rules is None:
                raise ValueError(f"node {node.name!r} has neither a CBLA nor a prescribed engine")
            reflex = reflex_engine(node, seed)
            first = check_engine(engine) if engine else node.start_engine
            if {"cbla": cbla, "prescribed": rules, "hybrid": reflex}[first] is None:
                first = "prescribed" if cbla is None else "cbla"
            wire = wires.get(node.output)
            runner = NodeRunner(np_, cbla, rules, first, reflex, wire.min_period if wire is not None else 0.0)
            # a restored engine's pending prediction belongs to the run that saved it
            runner.resume_pending = node.name in learners
            runners.append(runner)
        return runners

    def _groups(self) -> list[RateGroup]:
        slot = {name: i for i, name in enumerate(self.plan.values)}
        raw = ValueView(self.values, slot)
        by_period: dict[float, list[NodeRunner]] = {}
        for r in self.runners:
            by_period.setdefault(r.plan.node.period, []).append(r)
        groups = [
            RateGroup(p, rs, self.values, self.plan.value_lo, self.plan.value_span, self.io.targets, raw)
            for p, rs in by_period.items()
        ]
        for g in groups:
            g.sink = self.sink
        self.io.on_sample.append(Samples(groups, self.values))  # every group's sample() in one pass
        self.reflexes = Reflexes(self.runners, self.values, self.plan.value_lo, self.plan.value_span,
                                 self.io.targets, raw)
        self.reflexes.sink = self.sink
        return groups

    # -- running ---------------------------------------------------------

    def start(self) -> None:
        """Start the backend and schedule the I/O cycle and every rate group."""
        if self.started:
            return
        self.backend.start(self.graph, self.seed)
        self.io.bind()
        self.scheduler.add("io", self.io_period, self._io, priority=IO_PRIORITY)
        if self.activities.nodes:
            self.scheduler.add("activity", self.activities.period(), lambda t: self.activities.update(),
                               priority=ACTIVITY_PRIORITY)
        if self.reflexes.runners:
            self.scheduler.add("reflex", self.io_period, self.reflexes.tick, priority=REFLEX_PRIORITY)
        for g in self.groups:
            self.scheduler.add(f"nodes@{g.period:g}s", g.period, g.tick, priority=NODE_PRIORITY)
        self.started = True

    def run(self, until: float, clock: Clock) -> float:
        """Run up to (not including) run time ``until`` seconds; returns the time reached."""
        if not self.started:
            self.start()
        self.time = self.scheduler.run(until, clock)
        return self.time

    def stop(self) -> None:
        """Make :meth:`run` return after the task now running."""
        self.scheduler.stop()

    def close(self) -> None:
        """Every output to its safe state, then backend and sink closed (idempotent)."""
        if self.closed:
            return
        self.closed = True
        try:
            if self.started:
                self.io.targets.fill(0.0)
                self.io.levels.fill(0.0)
                self.backend.safe_state()
        finally:
            try:
                self.backend.close()
            finally:
                if self.sink is not None:
                    self.sink.close()

    def _io(self, t: float) -> None:
        while self.switches and self.switches[0].time <= t:
            s = self.switches.pop(0)
            self._switch(t, s.engine, s.scope)
        while self.marks and self.marks[0].time <= t:
            self._event(self.marks.pop(0))
        self.io(t)

    # -- switching ---------------------------------------------------------

    def switch(self, engine: str, scope: str | None = None) -> list[str]:
        """Switch the sculpture, a cluster or a node to ``engine`` from the next tick on.

        Returns the names of the nodes that switched (nodes without that
        engine, or already on it, keep running as they are).
        """
        return self._switch(self.time, check_engine(engine), scope)

    def _switch(self, t: float, engine: EngineName, scope: str | None) -> list[str]:
        switched = []
        for name in scope_nodes(self.graph, scope):
            runner = self.by_name[name]
            if runner.switch(engine):
                switched.append(name)
                self._event(switch_event(t, runner, engine, scope))
        return switched

    # -- reporting ---------------------------------------------------------

    def _event(self, event: Event) -> None:
        self.events += 1
        if self.sink is not None:
            self.sink.event(event)

    def _overrun(self, task: Task, t: float, missed: int) -> None:
        self._event(Event(t, "overrun", task.name, {"missed": missed}))

    def active_nodes(self) -> int:
        """Nodes not idle at their last tick."""
        return sum(1 for r in self.runners if not r.idle)

    def node_ticks(self) -> int:
        return sum(r.ticks for r in self.runners)

    def engines(self) -> dict[str, Any]:
        """Node name -> its CBLA engine (for snapshots)."""
        return {r.name: r.cbla for r in self.runners if r.cbla is not None}
