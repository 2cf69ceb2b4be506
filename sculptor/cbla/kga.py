"""Knowledge Gain Assessor of one region (thesis 3.1.3, Figure 3.3; IAC steps 6-10).

Plain Python floats in fixed-size rings: one region sees one error per tick,
and the windows are a handful of values long.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: The error history starts at this value (the original's error list started at 1.0).
INITIAL_ERROR = 1.0


@dataclass
class KGA:
    """Mean error, metaM, reward and action value of one region.

    Parameters
    ----------
    window : int
        delta, the number of recent errors averaged into the mean error <e(t+1)>.
    offset : int
        tau, how far back metaM's window <e(t+1-tau)> lies.
    smoothing : int
        How many recent rewards are averaged into the action value q.

    Notes
    -----
    The error ring holds the last ``window + offset`` errors, padded with
    :data:`INITIAL_ERROR` before any were seen, so a young region's metaM is
    the initial error and its first rewards are large (curiosity for the new).
    """

    window: int
    offset: int
    smoothing: int
    errors: list[float] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    n_rewards: int = 0

    def __post_init__(self) -> None:
        if not self.errors:
            self.errors = [INITIAL_ERROR] * (self.window + self.offset)
        if not self.rewards:
            self.rewards = [0.0] * self.smoothing

    @property
    def mean_error(self) -> float:
        """<e(t+1)>: mean of the last `window` errors (split criterion 2, eq. 3.4)."""
        return sum(self.errors[-self.window:]) / self.window

    @property
    def meta_error(self) -> float:
        """metaM's prediction <e(t+1-tau)>: mean of the window `offset` ticks back."""
        n = len(self.errors)
        return sum(self.errors[n - self.window - self.offset:n - self.offset]) / self.window

    @property
    def action_value(self) -> float:
        """q: mean of the last `smoothing` rewards (0 before any)."""
        n = min(self.n_rewards, self.smoothing)
        return sum(self.rewards[-n:]) / n if n else 0.0

    def add(self, error: float) -> float:
        """Record one prediction error; return the reward <e(t+1-tau)> - <e(t+1)> (IAC step 9)."""
        self.add_error(error)
        return self.rewards[-1]

    def add_error(self, error: float) -> tuple[float, float]:
        """:meth:`add` for the engine's tick: return (mean error, action value) after it.

        The same sums as the properties, computed once.
        """
        errors = self.errors
        del errors[0]
        errors.append(error)
        n = len(errors)
        w, o = self.window, self.offset
        mean = sum(errors[n - w:]) / w                  # mean_error
        reward = sum(errors[n - w - o:n - o]) / w - mean  # meta_error - mean_error
        rewards = self.rewards
        del rewards[0]
        rewards.append(reward)
        self.n_rewards += 1
        k = self.n_rewards if self.n_rewards < self.smoothing else self.smoothing
        return mean, sum(rewards[-k:]) / k               # action_value (k >= 1 here)

    def copy(self) -> KGA:
        """A child's KGA: it inherits its parent's errors and rewards (Figure 3.4)."""
        return KGA(self.window, self.offset, self.smoothing, list(self.errors),
                   list(self.rewards), self.n_rewards)

    def to_state(self) -> dict:
        return {"errors": list(self.errors), "rewards": list(self.rewards), "n_rewards": self.n_rewards}

    @classmethod
    def from_state(cls, window: int, offset: int, smoothing: int, state: dict) -> KGA:
        return cls(window, offset, smoothing, [float(e) for e in state["errors"]],
                   [float(r) for r in state["rewards"]], int(state["n_rewards"]))
