"""The prescribed engine: a node's designer-written rules run tick by tick (thesis 4.5.5).

At every tick, in this order:

1. each rule's trigger updates its hysteresis state: it becomes active when
   every `on` comparison holds and, once active, stays active until any `off`
   comparison holds (with no `off`, until the `on` comparisons stop holding);
2. a rule is *in force* while its trigger is active or, after the trigger
   released, until its action's `hold` seconds since the rule came into force
   have passed; the first rule in force whose `unless` comparisons do not all
   hold wins and its action sets the output;
3. with no rule winning, a running random activation keeps the output; else,
   at every `every` seconds a random activation fires with probability p (the
   rule's own, or the cluster activity node's read from the inputs), raised to
   1 - (1 - p)(1 - p_n) when a neighbour is active (output above 0.5), and
   lasts its action's `hold` (or `every`) seconds;
4. otherwise the `otherwise` action applies.

Ticks that span several `every` intervals (a Half-Fin ticks every 5 s, its
random check is every 1 s) draw once with 1 - (1 - p)^k for the k checks
they span, so the activation rate per second does not depend on the node
period; checks that fall while a rule or an activation acts are not drawn.
The engine draws from its own seeded numpy Generator; the same seed
and inputs give the same levels.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from sculptor.graph import Action, Prescribed, Trigger
from sculptor.prescribed.actions import check_action, level_at
from sculptor.prescribed.conditions import all_hold, any_holds, check_compare, reading

NEIGHBOUR_ACTIVE_ABOVE = 0.5
"""A neighbour whose output is above this level counts as active (as the cluster activity node counts)."""

RANDOM = -1
"""Source id of a random activation (rules are 0..n-1; None is `otherwise`)."""


def _released(trigger: Trigger, inputs: Mapping[str, float]) -> bool:
    """An active trigger releases when any `off` holds, or with no `off`, when `on` stops holding."""
    if trigger.off:
        return any_holds(trigger.off, inputs)
    return not all_hold(trigger.on, inputs)


def _virtual(name: str) -> str:
    """The input key of a node's output."""
    return name if name.startswith("node:") else f"node:{name}"


class PrescribedEngine:
    """Runs one node's :class:`~sculptor.graph.Prescribed` rules.

    Parameters
    ----------
    spec : Prescribed
        The compiled rules.
    seed : int
        Seed of the engine's numpy Generator (random activation only).
    activity : str or None
        Name of the cluster activity node whose probability a random
        activation without its own probability uses; read from the tick's
        inputs as ``node:<activity>``.
    name : str
        The node's name, used in error messages.

    Attributes
    ----------
    output_ : float
        The level returned by the last tick.
    """

    def __init__(self, spec: Prescribed, seed: int, activity: str | None = None, name: str = "node"):
        self.spec = spec
        self.seed = seed
        self.activity = activity
        self.name = name
        self._validate()
        self.rng_ = np.random.default_rng(seed)
        self.output_ = 0.0
        self.time_: float | None = None
        self.active_ = [False] * len(spec.rules)
        self.since_: list[float | None] = [None] * len(spec.rules)  # when each rule last came into force
        self.source_: int | None = None
        self.source_since_ = 0.0
        self.random_until_ = -math.inf
        self.next_check_: float | None = None

    def _validate(self) -> None:
        spec, where = self.spec, f"prescribed rules of {self.name}"
        for i, rule in enumerate(spec.rules):
            at = f"{where}, rule {i + 1}"
            if not rule.trigger.on:
                raise ValueError(f"{at}: the trigger needs at least one 'on' comparison")
            for c in rule.trigger.on + rule.trigger.off + rule.unless:
                check_compare(c, at)
            check_action(rule.action, at)
        check_action(spec.otherwise, f"{where}, 'otherwise'")
        r = spec.random
        if r is not None:
            at = f"{where}, random activation"
            check_action(r.action, at)
            if not r.every > 0:
                raise ValueError(f"{at}: 'every' must be a positive number of seconds")
            for label, p in (("probability", r.probability), ("neighbour_probability", r.neighbour_probability)):
                if p is not None and not 0.0 <= p <= 1.0:
                    raise ValueError(f"{at}: '{label}' {p!r} must lie in [0, 1]")
            if r.probability is None and self.activity is None:
                raise ValueError(
                    f"{at} uses the cluster's probability but no cluster activity node was given; "
                    "declare an activity node for the cluster or give the activation a probability"
                )

    @property
    def inputs(self) -> tuple[str, ...]:
        """Every input name a tick reads, in first-use order (for the runtime to supply)."""
        names: list[str] = []
        for rule in self.spec.rules:
            names += [c.input for c in rule.trigger.on + rule.trigger.off + rule.unless]
        r = self.spec.random
        if r is not None:
            names += [_virtual(n) for n in r.neighbours]
            if r.probability is None:
                names.append(_virtual(self.activity))
        return tuple(dict.fromkeys(names))

    def tick(self, t: float, inputs: Mapping[str, float]) -> float:
        """The node's output level at time `t` (seconds) for this tick's raw `inputs`.

        Raises
        ------
        ValueError
            When an input the rules read is missing, or time goes backwards.
        """
        if self.time_ is not None and t < self.time_:
            raise ValueError(f"{self.name}: prescribed tick at t={t} s is before the previous tick at {self.time_} s")
        dt = 0.0 if self.time_ is None else t - self.time_
        checks = self._checks_due(t)
        source, action = self._winner(t, inputs)
        if source is None and self.spec.random is not None:
            source, action = self._random(t, inputs, checks)
        if source != self.source_:
            self.source_, self.source_since_ = source, t
        level = level_at(action, self.output_, t - self.source_since_, dt)
        self.output_ = min(max(level, 0.0), 1.0)
        self.time_ = t
        return self.output_

    def resume(self, level: float | None = None) -> None:
        """Pick up again after a pause (the node ran its CBLA engine meanwhile).

        The next tick is treated like a first one: no ramp step over the
        pause and no catch-up of the random checks it missed. `level`, when
        given, is the node's output now, where ramps and `hold` continue from.
        """
        self.time_ = None
        self.next_check_ = None
        if level is not None:
            self.output_ = min(max(float(level), 0.0), 1.0)

    @property
    def acting(self) -> bool:
        """True while one of the rules (not `otherwise`, not a random activation) set the last tick's level."""
        return self.source_ is not None and self.source_ != RANDOM

    def follow(self, level: float) -> None:
        """The output is at `level`, set by another engine (a reflex's CBLA): ramps and holds start from it."""
        self.output_ = min(max(float(level), 0.0), 1.0)

    def _winner(self, t: float, inputs: Mapping[str, float]) -> tuple[int | None, Action]:
        """Update every trigger, then the first rule in force and not vetoed by `unless`."""
        winner: tuple[int | None, Action] = (None, self.spec.otherwise)
        for i, rule in enumerate(self.spec.rules):
            trig = rule.trigger
            if not self.active_[i]:
                if all_hold(trig.on, inputs):
                    self.active_[i], self.since_[i] = True, t
            elif _released(trig, inputs):
                self.active_[i] = False
            since, hold = self.since_[i], rule.action.hold
            held = since is not None and hold is not None and t < since + hold
            if (self.active_[i] or held) and winner[0] is None and not (rule.unless and all_hold(rule.unless, inputs)):
                winner = (i, rule.action)
        return winner

    def _checks_due(self, t: float) -> int:
        """How many random checks fell since the previous tick; the schedule runs even while rules act."""
        r = self.spec.random
        if r is None:
            return 0
        if self.next_check_ is None:
            self.next_check_ = t + r.every
        if t < self.next_check_:
            return 0
        checks = int((t - self.next_check_) // r.every) + 1
        self.next_check_ += checks * r.every
        return checks

    def _random(self, t: float, inputs: Mapping[str, float], checks: int) -> tuple[int | None, Action]:
        """A running or newly drawn random activation, else `otherwise`."""
        r = self.spec.random
        if t < self.random_until_:
            return RANDOM, r.action
        if checks:
            p = r.probability if r.probability is not None else reading(inputs, _virtual(self.activity))
            if any(reading(inputs, _virtual(n)) > NEIGHBOUR_ACTIVE_ABOVE for n in r.neighbours):
                p = 1.0 - (1.0 - p) * (1.0 - r.neighbour_probability)
            if self.rng_.random() < 1.0 - (1.0 - min(max(p, 0.0), 1.0)) ** checks:
                self.random_until_ = t + (r.action.hold if r.action.hold is not None else r.every)
                return RANDOM, r.action
        return None, self.spec.otherwise

    def get_state(self) -> dict[str, Any]:
        """Plain JSON-able state, the Generator's included."""
        return {
            "output": self.output_,
            "time": self.time_,
            "active": list(self.active_),
            "since": list(self.since_),
            "source": self.source_,
            "source_since": self.source_since_,
            "random_until": None if self.random_until_ == -math.inf else self.random_until_,
            "next_check": self.next_check_,
            "rng": self.rng_.bit_generator.state,
        }

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore :meth:`get_state` output; the engine continues bit-for-bit.

        Raises
        ------
        ValueError
            When the state belongs to a node with another number of rules.
        """
        if len(state["active"]) != len(self.spec.rules):
            raise ValueError(
                f"{self.name}: saved prescribed state has {len(state['active'])} rules, the node has {len(self.spec.rules)}"
            )
        self.output_ = float(state["output"])
        self.time_ = state["time"]
        self.active_ = [bool(a) for a in state["active"]]
        self.since_ = [None if s is None else float(s) for s in state["since"]]
        self.source_ = state["source"]
        self.source_since_ = float(state["source_since"])
        self.random_until_ = -math.inf if state["random_until"] is None else float(state["random_until"])
        self.next_check_ = state["next_check"]
        self.rng_.bit_generator.state = state["rng"]
