"""Behaviour nodes at run time: one engine or both, ticked in groups of equal period.

Nodes of one period share one scheduler task (a :class:`RateGroup`): one
heap operation per group and instant instead of one per node, one
vectorised average and normalisation for all of the group's sensors, then a
short Python step per node. That keeps a node tick to a few calls beyond its
engine's own.
"""

from __future__ import annotations

import math

from collections.abc import Iterator, Mapping
from operator import attrgetter
from typing import Any, Protocol

import numpy as np

from sculptor.cbla.params import DEFAULTS, action_bounds
from sculptor.contracts.blocks import BlockLayout, TickBlock
from sculptor.contracts.events import Event
from sculptor.contracts.sink import Sink
from sculptor.contracts.switching import EngineName
from sculptor.contracts.ticks import ENGINE_CODES
from sculptor.runtime.plan import NodePlan

_LEVEL, _RESULT, _CODE = attrgetter("level"), attrgetter("result"), attrgetter("code")  # what a block packs of each runner
_CBLA, _PRESCRIBED, _REFLEX = (float(ENGINE_CODES[e]) for e in ("cbla", "prescribed", "reflex"))


class Learner(Protocol):
    """The CBLA engine as the runtime uses it (docs/contracts.md "CBLA engine")."""

    def tick(self, sensors: np.ndarray, taken: np.ndarray | None = None) -> Any: ...

    def resume(self, sensors: np.ndarray) -> Any: ...


class RuleEngine(Protocol):
    """The prescribed engine as the runtime uses it: raw inputs in, a level 0..1 out."""

    acting: bool

    def tick(self, t: float, inputs: Mapping[str, float]) -> float: ...

    def resume(self, level: float | None = None) -> None: ...

    def follow(self, level: float) -> None: ...


class ValueView(Mapping[str, float]):
    """Read-only name -> current raw value over the run's value vector (no copy per tick)."""

    def __init__(self, values: np.ndarray, slot: Mapping[str, int]):
        self._values = values
        self._slot = slot

    def __getitem__(self, name: str) -> float:
        return float(self._values[self._slot[name]])

    def __iter__(self) -> Iterator[str]:
        return iter(self._slot)

    def __len__(self) -> int:
        return len(self._slot)


class NodeRunner:
    """One behaviour node: its engines, which one runs, and where it writes.

    Parameters
    ----------
    plan : NodePlan
        The node's slots in the run's vectors.
    cbla, prescribed : engine or None
        At least one is given.
    engine : {"cbla", "prescribed", "hybrid"}
        The engine that runs first.
    reflex : RuleEngine or None
        The node's prescribed ``when`` rules alone, for hybrid mode: checked
        every I/O cycle by :class:`Reflexes`, while CBLA chooses at the node's
        ticks everything the rules leave alone (docs/cbla.md "Reflex").
    reflex_gap : float
        The shortest time from any change of the output to one the reflex
        makes: an SMA wire's ``min_period``, which the compiler holds its
        node's period to (E304), so a reflex (a flapping sensor, a pulse, an
        answer right after a CBLA tick) cannot cycle the wire faster; 0 for
        any other output.
    """

    __slots__ = (
        "name", "cluster", "plan", "cbla", "prescribed", "reflex", "engine", "resume_pending",
        "action_lo", "action_scale", "output_index", "virtual_index", "idle", "ticks", "level", "result", "code",
        "_reflexed", "_level_sum", "_cycles", "reflex_gap", "_changed_at",
    )

    def __init__(self, plan: NodePlan, cbla: Learner | None, prescribed: RuleEngine | None, engine: EngineName,
                 reflex: RuleEngine | None = None, reflex_gap: float = 0.0):
        node = plan.node
        self.name = node.name
        self.cluster = node.cluster
        self.plan = plan
        self.cbla = cbla
        self.prescribed = prescribed
        self.reflex = reflex if cbla is not None else None
        self.engine: EngineName = engine
        self.resume_pending = False
        lo, hi = _action_bounds(node.cbla)
        self.action_lo, self.action_scale = lo, 1.0 / (hi - lo)
        self.output_index = plan.output_index
        self.virtual_index = plan.virtual_index
        self.idle = False
        self.ticks = 0
        self.level = 0.0
        self.result: Any = None  # the CBLA engine's last tick result; None after a prescribed tick
        self.code = _CBLA if engine != "prescribed" else _PRESCRIBED  # ENGINE_CODES of who set the output last
        self._reflexed = False  # the reflex set the output since the last tick
        self._level_sum, self._cycles = 0.0, 0  # output levels the exchanges carried since the last tick
        self.reflex_gap = reflex_gap
        self._changed_at = -math.inf  # when the output level last changed, by any engine

    def has(self, engine: EngineName) -> bool:
        if engine == "hybrid":
            return self.reflex is not None
        return (self.cbla if engine == "cbla" else self.prescribed) is not None

    def switch(self, engine: EngineName) -> bool:
        """Run ``engine`` from the next tick on; False when the node lacks it or already runs it."""
        if engine == self.engine or not self.has(engine):
            return False
        if engine == "prescribed":
            self.prescribed.resume(self.level)  # ramps and holds continue from the output now
        elif self.engine == "prescribed":
            self.resume_pending = True  # the pending prediction is stale after a pause
        self.engine = engine
        self.idle = False
        return True

    def tick(self, t: float, sensors: np.ndarray, raw: ValueView) -> float:
        """One node tick: returns the output level 0..1 for the node's channel."""
        self.ticks += 1
        if self.engine == "prescribed":
            level = float(self.prescribed.tick(t, raw))
            level = 0.0 if not level > 0.0 else 1.0 if level > 1.0 else level
            self.idle = level == 0.0
            self._set(t, level)
            self.result = None
            self.code = _PRESCRIBED
            return level
        if self.resume_pending:
            self.resume_pending = False
            res = self.cbla.resume(sensors)
        elif self._reflexed:  # what the outputs carried over the period is the exemplar's action
            res = self.cbla.tick(sensors, np.array([self.action_lo + self._level_sum / (self._cycles * self.action_scale)]))
        else:
            res = self.cbla.tick(sensors)
        self._reflexed, self._level_sum, self._cycles = False, 0.0, 0
        self.result = res
        self.idle = bool(res.idle)
        if self.engine == "hybrid" and self.reflex.acting:  # the reflex keeps the output it set
            self.code = _REFLEX
            return self.level
        level = (float(res.action[0]) - self.action_lo) * self.action_scale
        level = 0.0 if level < 0.0 else 1.0 if level > 1.0 else level
        self._set(t, level)
        self.code = _CBLA
        return level

    def _set(self, t: float, level: float) -> None:
        if level != self.level:
            self._changed_at = t
        self.level = level

    def react(self, t: float, raw: ValueView) -> bool:
        """One I/O cycle of the reflex; True when it changed the output (now :attr:`level`).

        The level the cycle's exchange carried is added to the period's sum
        first, so the next CBLA tick learns the mean output of its period.
        Once the rules let go, the reflex's last level stays until CBLA's next tick.
        """
        current = self.level
        self._level_sum += current
        self._cycles += 1
        reflex = self.reflex
        reflex.follow(current)
        level = float(reflex.tick(t, raw))
        if not reflex.acting:
            return False
        self._reflexed = True
        level = 0.0 if not level > 0.0 else 1.0 if level > 1.0 else level
        if level == current or t - self._changed_at < self.reflex_gap:
            return False  # an SMA wire keeps its level for its min_period after any change
        self._set(t, level)
        self.result, self.code, self.idle = None, _REFLEX, level == 0.0
        return True


def _action_bounds(cbla: Mapping[str, Any] | None) -> tuple[float, float]:
    """The action space mapped onto output levels 0..1 (a single action: the span from it to one above)."""
    if not cbla:
        return 0.0, 1.0
    lo, hi = action_bounds({**DEFAULTS, **cbla})
    return (float(lo), float(hi)) if hi > lo else (float(lo), float(lo) + 1.0)


class RateGroup:
    """All nodes of one period: their sensor averages and their ticks.

    Every I/O cycle :meth:`sample` adds the fresh value vector's entries of
    the group's sensors to a running sum; a group tick averages them over
    the period since the last tick (the thesis' averaging of samples over a
    node's loop), normalises them to 0..1 with the channel ranges, and ticks
    every node in graph order. The first sample after a tick is left out:
    it was read by the exchange that carried the tick's actions, before they
    applied, so every sensor vector reflects the node's previous action.
    """

    def __init__(
        self,
        period: float,
        runners: list[NodeRunner],
        values: np.ndarray,
        lo: np.ndarray,
        span: np.ndarray,
        targets: np.ndarray,
        raw: ValueView,
    ):
        self.period = period
        self.runners = runners
        self.values = values
        self.targets = targets
        self.raw = raw
        self.sink: Sink | None = None
        index = np.concatenate([r.plan.sensor_index for r in runners]) if runners else np.zeros(0, np.intp)
        self.index = index
        self.lo = lo[index]
        self.inv_span = 1.0 / span[index]
        self._sum = np.zeros(len(index))
        self._tmp = np.zeros(len(index))
        self._norm = np.zeros(len(index))
        self._n = 0
        self._skip = False
        bounds = np.cumsum([0] + [len(r.plan.sensor_index) for r in runners])
        self._views = [self._norm[a:b] for a, b in zip(bounds[:-1], bounds[1:])]
        self.layout = BlockLayout(tuple(r.name for r in runners), tuple(np.diff(bounds).tolist()),
                                  tuple(r.action_lo for r in runners), tuple(r.action_scale for r in runners))
        self._steps: list | None = None

    def sample(self) -> None:
        """Add the current value vector to the group's running sums (not the one read before the actions applied)."""
        if self._skip:
            self._skip = False
            return
        self.values.take(self.index, out=self._tmp)
        np.add(self._sum, self._tmp, out=self._sum)
        self._n += 1

    def tick(self, t: float) -> None:
        """Average, normalise, tick every node, write outputs and virtual inputs."""
        norm = self._norm
        if self._n:
            np.multiply(self._sum, 1.0 / self._n, out=norm)
            self._sum.fill(0.0)
            self._n = 0
        else:  # no I/O cycle since the last tick: the newest values
            np.take(self.values, self.index, out=norm)
        norm -= self.lo
        norm *= self.inv_span
        np.clip(norm, 0.0, 1.0, out=norm)
        targets, values, raw = self.targets, self.values, self.raw
        if self._steps is None:  # each node's bound tick and slots, looked up once
            self._steps = [(r.tick, r.output_index, r.virtual_index, v) for r, v in zip(self.runners, self._views)]
        for tick, output, virtual, sensors in self._steps:
            level = tick(t, sensors, raw)
            targets[output] = level
            values[virtual] = level
        self._skip = True
        if self.sink is not None:
            runners = self.runners
            self.sink.ticks(TickBlock.pack(t, self.layout, map(_LEVEL, runners), map(_RESULT, runners), norm,
                                           map(_CODE, runners)))


class Reflexes:
    """Every hybrid node's reflex, once per I/O cycle, right after the exchange (docs/cbla.md "Reflex").

    A rule that comes into force sets the node's output target at once, so
    the next exchange carries it: the answer to a trigger takes one I/O
    cycle, not a node period. Each change is recorded as a ``reflex`` tick
    row at the cycle's time (the sensors as read then, no learner fields).
    """

    def __init__(self, runners: list[NodeRunner], values: np.ndarray, lo: np.ndarray, span: np.ndarray,
                 targets: np.ndarray, raw: ValueView):
        self.runners = [r for r in runners if r.reflex is not None]
        self.values, self.targets, self.raw = values, targets, raw
        self.sink: Sink | None = None
        self._lo = {r.name: lo[r.plan.sensor_index] for r in self.runners}
        self._span = {r.name: span[r.plan.sensor_index] for r in self.runners}
        self._layouts = {r.name: BlockLayout((r.name,), (len(r.plan.sensor_index),), (r.action_lo,), (r.action_scale,))
                         for r in self.runners}

    def tick(self, t: float) -> None:
        targets, values, raw = self.targets, self.values, self.raw
        for r in self.runners:
            if r.engine == "hybrid" and r.react(t, raw):
                targets[r.output_index] = r.level
                values[r.virtual_index] = r.level
                if self.sink is not None:
                    seen = np.clip((values[r.plan.sensor_index] - self._lo[r.name]) / self._span[r.name], 0.0, 1.0)
                    self.sink.ticks(TickBlock.pack(t, self._layouts[r.name], (r.level,), (None,), seen, (_REFLEX,)))


class Samples:
    """Every rate group's :meth:`RateGroup.sample` in one gather and, mostly, one addition.

    The groups' running sums become views of one vector over all of their
    sensors; a cycle where no group leaves its sample out adds the whole
    gather at once (the same sums, element by element, as each group's own
    :meth:`~RateGroup.sample`).
    """

    def __init__(self, groups: list[RateGroup], values: np.ndarray):
        self.groups = groups
        self.values = values
        self.index = np.concatenate([np.zeros(0, np.intp), *(g.index for g in groups)])
        self._sum = np.zeros(len(self.index))
        self._parts = []
        a = 0
        for g in groups:
            b = a + len(g.index)
            self._sum[a:b] = g._sum
            g._sum = self._sum[a:b]
            self._parts.append((g, slice(a, b)))
            a = b

    def __call__(self) -> None:
        fresh = self.values[self.index]
        groups = self.groups
        for g in groups:
            if g._skip:
                break
        else:
            _add(self._sum, fresh, self._sum)
            for g in groups:
                g._n += 1
            return
        for g, part in self._parts:
            if g._skip:
                g._skip = False
            else:
                _add(g._sum, fresh[part], g._sum)
                g._n += 1


_add = np.add


def switch_event(t: float, runner: NodeRunner, engine: EngineName, scope: str | None) -> Event:
    """The recorder's event for one node's engine switch."""
    return Event(t, "switch", runner.name, {"engine": engine, "scope": scope})
