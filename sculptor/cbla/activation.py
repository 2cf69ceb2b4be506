"""Action-selection arithmetic: adaptive epsilon, relative action value, output cap, idle mode.

Scalar maths in plain Python floats: these run once per tick on one number,
where a numpy call would cost more than the arithmetic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sculptor.cbla.params import logit_complement


def adaptive_epsilon(q: float, eps_min: float, eps_max: float, q_min: float, q_max: float) -> float:
    """Exploration probability from the action value, eq. 3.1a-c.

    Linear between (q_min, eps_max) and (q_max, eps_min), clamped outside.
    """
    if q < q_min:
        return eps_max
    if q > q_max:
        return eps_min
    m = (eps_max - eps_min) / (q_min - q_max)  # eq. 3.1b
    b = eps_max - m * q_min  # eq. 3.1c
    return m * q + b


def output_cap(x: float, b: float, k: float) -> float:
    """Maximum output level m_max for knowledge-gain potential x, eq. 3.6a-b."""
    a = logit_complement(b)  # eq. 3.6b
    z = a - k * x if x else a  # k may be infinite (a tiny sigmoid_c): at x = 0 the cap is b
    if z > 700.0:  # exp overflow: the cap is zero to double precision
        return 0.0
    return 1.0 / (1.0 + math.exp(z))


@dataclass
class RelativeValue:
    """Relative action value over a window of W previous values, eq. 3.7-3.9.

    Keeps the last W squared action values (eq. 3.7) and their running sum
    so each tick costs O(1).
    """

    window: int
    sensitivity: float
    history: list[float] = field(default_factory=list)
    head: int = 0
    total: float = 0.0

    def update(self, q: float) -> float:
        """Return q^2 / max(mean of the previous W q^2, nu) (eq. 3.8, 3.9), then record q."""
        q2 = q * q
        n = len(self.history)
        mean = self.total / n if n else 0.0  # eq. 3.8 over the values seen so far
        rel = q2 / max(mean, self.sensitivity)  # eq. 3.9
        if n < self.window:
            self.history.append(q2)
            self.total += q2
        else:
            self.total += q2 - self.history[self.head]
            self.history[self.head] = q2
            self.head = (self.head + 1) % self.window
        return rel

    def to_state(self) -> dict:
        return {"history": list(self.history), "head": self.head, "total": self.total}

    def load(self, state: dict) -> None:
        self.history = [float(v) for v in state["history"]]
        self.head = int(state["head"])
        self.total = float(state["total"])


@dataclass
class IdleMode:
    """Threshold Idle Mode (thesis 3.1.5, "Action Selection").

    Enters idle when the knowledge-gain potential (a relative action value)
    falls below `enter`, but only after `min_active` active ticks; leaves it
    when the potential exceeds `exit` or its change since the last tick
    exceeds `change`. The potential is never negative, so with `change` equal
    to `exit` (the defaults) a change alone never wakes the node: a lower
    `change` lets a sudden rise that stays under `exit` wake it.
    """

    enter: float
    exit: float
    min_active: int
    change: float = math.inf
    idle: bool = False
    active_ticks: int = 0
    last: float = 0.0

    def update(self, potential: float) -> bool:
        """Advance one tick with the current potential; return whether the node is idle."""
        change = abs(potential - self.last)
        self.last = potential
        if self.idle:
            if potential > self.exit or change > self.change:
                self.idle = False
                self.active_ticks = 0
        else:
            self.active_ticks += 1
            if potential < self.enter and self.active_ticks >= self.min_active:
                self.idle = True
        return self.idle

    def to_state(self) -> dict:
        return {"idle": self.idle, "active_ticks": self.active_ticks, "last": self.last}

    def load(self, state: dict) -> None:
        self.idle = bool(state["idle"])
        self.active_ticks = int(state["active_ticks"])
        self.last = float(state["last"])
