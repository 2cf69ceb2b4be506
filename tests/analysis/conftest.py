"""Small synthetic logs written with the real Recorder, with hand-computable activations."""

from __future__ import annotations

import pytest

from sculptor.record import Recorder, SessionInfo


def _tick(t, node, output, **kw):
    base = {"time": t, "node": node, "engine": "cbla", "sensors": [0.5], "output": output, "prediction": [0.5],
            "error": 0.1, "region": 0, "regions": 1, "action_value": 0.0, "best_action": output, "epsilon": 0.3,
            "explored": False, "relative_action_value": 1.0, "m_max": 1.0, "idle": False}
    base.update(kw)
    return base


@pytest.fixture(scope="session")
def small_log(tmp_path_factory):
    """Three nodes over 4 s; see tests/analysis/test_metrics.py for the hand-computed levels (read-only)."""
    path = tmp_path_factory.mktemp("logs") / "small.sqlite"
    with Recorder.create(path, SessionInfo(clusters={"c1.a": "c1", "c1.b": "c1", "c2.a": "c2"})) as rec:
        for t, out in [(0.0, 0.2), (0.5, 0.4), (1.0, 1.0), (1.5, 0.0), (2.0, 0.6), (2.5, 0.6), (3.0, 0.0)]:
            rec.tick(_tick(t, "c1.a", out))
        for t, out in [(0.0, 0.8), (2.0, 0.2)]:
            rec.tick(_tick(t, "c1.b", out))
        rec.tick(_tick(1.0, "c2.a", 0.4))
        rec.event(1.0, "trigger", None, {})
    return path


@pytest.fixture(scope="session")
def sample_log(tmp_path_factory):
    """Node X ramps k/100 at t = k s, node Y holds 0.5; X at (0, 0), Y at (3, 4) (read-only)."""
    path = tmp_path_factory.mktemp("logs") / "samples.sqlite"
    graph = {"nodes": [{"name": "X", "cluster": "k", "position": [0, 0]},
                       {"name": "Y", "cluster": "k", "position": [3, 4]}]}
    with Recorder.create(path, SessionInfo(graph=graph)) as rec:
        for k in range(41):
            rec.tick(_tick(float(k), "X", k / 100))
            rec.tick(_tick(float(k) + 0.25, "Y", 0.5))
    return path


@pytest.fixture
def make_tick():
    return _tick
