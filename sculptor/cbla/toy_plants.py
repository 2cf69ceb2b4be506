"""Small seeded plants for exercising an engine without a sculpture.

They are the toy experiments of the tests and benchmarks, shared so both run
exactly the same thing: the single Light node of thesis 5.1 and a
Half-Fin-sized node whose response changes at a given tick.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class LightPlant:
    """LED duty m in [0, 1] -> ambient-light reading 0.1 + 0.8 m^2 with noise 0.0005 + 0.06 m^2.

    The dim part is nearly noise-free and the bright part noisy (thesis 5.1).
    """

    seed: int
    rng: np.random.Generator = field(init=False, repr=False)
    n_sensors = 1

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)

    def initial(self) -> np.ndarray:
        """The reading before the first action."""
        return np.array([0.1])

    def step(self, action: np.ndarray) -> np.ndarray:
        """The reading after `action`."""
        m = float(action[0])
        return np.array([0.1 + 0.8 * m * m + self.rng.normal() * (0.0005 + 0.06 * m * m)])


@dataclass
class _StatefulPlant:
    """A plant whose readings are its state vector; the seed drives its noise."""

    seed: int
    rng: np.random.Generator = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)

    def initial(self) -> np.ndarray:
        """The readings before the first action."""
        return self.state.copy()


@dataclass
class ChangingFinPlant(_StatefulPlant):
    """A Half-Fin-sized plant (IR, accelerometer x and y; one SMA level) that changes at `change_at`.

    Each reading moves halfway from the last one toward a target set by the
    action, plus noise of standard deviation 0.01; at `change_at` the targets
    change completely (as if the fin were remounted and a visitor stood by).
    """

    change_at: int
    t: int = 0
    state: np.ndarray = field(default_factory=lambda: np.array([0.3, 0.5, 0.5]))
    n_sensors = 3

    def step(self, action: np.ndarray) -> np.ndarray:
        """The readings after `action`."""
        m = float(action[0])
        if self.t < self.change_at:
            target = np.array([0.3, 0.5 + 0.3 * m, 0.5 - 0.2 * m * m])
        else:
            target = np.array([0.6, 0.7 - 0.4 * m, 0.3 + 0.3 * m])
        self.t += 1
        noise = self.rng.normal(size=3) * 0.01
        self.state = np.clip(0.5 * self.state + 0.5 * target + noise, 0.0, 1.0)
        return self.state.copy()


@dataclass
class ReflexPlant(_StatefulPlant):
    """A test-bed Reflex node's view (4 sensors, one action): a scout IR reading and three linked levels.

    The IR reading follows a visitor who wanders in and out (a clipped random
    walk, independent of the action); the three linked nodes' output levels
    (virtual inputs) move a quarter of the way toward 0.2 + 0.6 m, 0.5 m and
    0.8 - 0.5 m each step, with noise of standard deviation 0.02.
    """

    state: np.ndarray = field(default_factory=lambda: np.array([0.2, 0.2, 0.0, 0.8]))
    n_sensors = 4

    def step(self, action: np.ndarray) -> np.ndarray:
        """The readings after `action`."""
        m = float(action[0])
        noise = self.rng.normal(size=4) * 0.02
        target = np.array([self.state[0], 0.2 + 0.6 * m, 0.5 * m, 0.8 - 0.5 * m])
        self.state = 0.75 * self.state + 0.25 * target + noise
        self.state[0] += 3.0 * noise[0]  # the visitor's random walk
        self.state = np.clip(self.state, 0.0, 1.0)
        return self.state.copy()
