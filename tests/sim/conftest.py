"""Shared helpers: a one-cluster test-bed-shaped sculpture and a driver loop."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from sculptor.backends.sim import Scenario, SimBackend
from sculptor.backends.sim.generate import generated_testbed


def make_backend(scenario: Scenario | None = None, seed: int = 1, clusters: int = 1, **kwargs) -> SimBackend:
    backend = SimBackend(scenario, **kwargs)
    backend.start_sculpture(generated_testbed(clusters), seed)
    return backend


def run(
    backend: SimBackend,
    outputs: Callable[[float], dict[str, float]] | dict[str, float],
    until: float,
    dt: float = 0.05,
    board: str = "c1",
    start: float = 0.0,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Exchange every ``dt`` from ``start`` to ``until``; the times and each input's readings."""
    times = np.round(np.arange(start + dt, until + dt / 2, dt), 9)
    rows = []
    for t in times:
        level = outputs(float(t)) if callable(outputs) else outputs
        rows.append(backend.exchange(board, level, float(t)).values)
    return times, {k: np.array([r[k] for r in rows]) for k in rows[0]}


@pytest.fixture
def backend() -> SimBackend:
    return make_backend()
