"""Knowledge Gain Assessor of one region (thesis 3.1.3, Figure 3.3; IAC steps 6-10).

Plain Python floats in fixed-size rings: one region sees one error per tick,
and the windows are a handful of values long.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class ValueRule:
    """How a region's errors become rewards and its rewards an action value q (the table's kga rows).

    Attributes
    ----------
    window : int
        delta, the number of recent errors averaged into the mean error <e(t+1)>.
    offset : int
        tau, how far back metaM's window <e(t+1-tau)> lies.
    smoothing : int
        The ``mean`` rule: how many recent rewards are averaged into q.
    rate : float or None
        The ``cumulative`` rule (the 2015 engine): q += rate x reward; None for the ``mean`` rule.
    rounding : float or None
        Rewards are rounded to multiples of this (the 2015 engine: 0.01 counts); None: not rounded.
    initial_error : float
        The error a root region's history starts filled with.
    """

    window: int
    offset: int
    smoothing: int
    rate: float | None = None
    rounding: float | None = None
    initial_error: float = 1.0

    @classmethod
    def from_params(cls, p: Mapping[str, Any]) -> ValueRule:
        return cls(p["kga_window"], p["kga_offset"], p["reward_smoothing"],
                   p["value_rate"] if p["action_value"] == "cumulative" else None,
                   p["reward_rounding"], p["initial_error"])


@dataclass
class KGA:
    """Mean error, metaM, reward and action value of one region.

    The error ring holds the last ``window + offset`` errors, padded with the
    rule's initial error before any were seen, so with the 2016 original's
    1.0 a young region's metaM is high and its first rewards are large
    (curiosity for the new). ``value`` is q as the rule last left it: the
    ``mean`` rule recomputes it from the rewards ring, the ``cumulative``
    rule adds to it, and a split's child may start it at 0 whatever its
    inherited rewards say (``child_value``).
    """

    rule: ValueRule
    errors: list[float] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    n_rewards: int = 0
    value: float = 0.0

    def __post_init__(self) -> None:
        if not self.errors:
            self.errors = [self.rule.initial_error] * (self.rule.window + self.rule.offset)
        if not self.rewards:
            self.rewards = [0.0] * self.rule.smoothing

    @property
    def mean_error(self) -> float:
        """<e(t+1)>: mean of the last `window` errors (split criterion 2, eq. 3.4)."""
        return sum(self.errors[-self.rule.window:]) / self.rule.window

    @property
    def meta_error(self) -> float:
        """metaM's prediction <e(t+1-tau)>: mean of the window `offset` ticks back."""
        n, w = len(self.errors), self.rule.window
        return sum(self.errors[n - w - self.rule.offset:n - self.rule.offset]) / w

    @property
    def action_value(self) -> float:
        """q, the region's action value (0 before any reward)."""
        return self.value

    def add(self, error: float) -> float:
        """Record one prediction error; return the reward <e(t+1-tau)> - <e(t+1)> (IAC step 9)."""
        self.add_error(error)
        return self.rewards[-1]

    def add_error(self, error: float) -> tuple[float, float]:
        """:meth:`add` for the engine's tick: return (mean error, action value) after it.

        The same sums as the properties, computed once.
        """
        rule = self.rule
        errors = self.errors
        del errors[0]
        errors.append(error)
        n = len(errors)
        w, o = rule.window, rule.offset
        mean = sum(errors[n - w:]) / w                  # mean_error
        reward = sum(errors[n - w - o:n - o]) / w - mean  # meta_error - mean_error
        if rule.rounding is not None:
            reward = round(reward / rule.rounding) * rule.rounding
        rewards = self.rewards
        del rewards[0]
        rewards.append(reward)
        self.n_rewards += 1
        if rule.rate is None:  # mean of the last rewards (k >= 1 here)
            k = self.n_rewards if self.n_rewards < rule.smoothing else rule.smoothing
            self.value = sum(rewards[-k:]) / k
        else:                  # cumulative
            self.value += rule.rate * reward
        return mean, self.value

    def copy(self, keep_value: bool = True) -> KGA:
        """A copy with its own lists: a merged region's, or (``keep_value`` False: starting at q = 0)
        a split child's, which inherits its parent's errors and rewards (Figure 3.4)."""
        return KGA(self.rule, list(self.errors), list(self.rewards), self.n_rewards,
                   self.value if keep_value else 0.0)

    def to_state(self) -> dict:
        return {"errors": list(self.errors), "rewards": list(self.rewards), "n_rewards": self.n_rewards,
                "value": self.value}

    @classmethod
    def from_state(cls, rule: ValueRule, state: dict) -> KGA:
        return cls(rule, [float(e) for e in state["errors"]], [float(r) for r in state["rewards"]],
                   int(state["n_rewards"]), float(state["value"]))
