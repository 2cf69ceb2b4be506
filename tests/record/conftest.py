"""Helpers for the recorder tests: tick records as the runtime would send them."""

from __future__ import annotations

import pytest


def tick(t: float, node: str, output: float, **fields) -> dict:
    """A full tick record mapping (learner fields default to plausible values)."""
    rec = {
        "time": t, "node": node, "engine": "cbla", "sensors": [0.1, 0.2], "output": output,
        "prediction": [0.1, 0.25], "error": 0.05, "region": 0, "regions": 1, "action_value": 0.01,
        "best_action": output, "epsilon": 0.3, "explored": False, "relative_action_value": 1.0,
        "m_max": 1.0, "idle": False,
    }
    rec.update(fields)
    return rec


@pytest.fixture
def make_tick():
    return tick
