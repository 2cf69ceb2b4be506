"""Save/load: plain data only, and a loaded engine continues bit-for-bit."""

import json

import numpy as np
import pytest

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine


def _plant(m, rng, ns):
    return np.clip(0.2 + 0.6 * m[0] ** 2 + (0.005 + 0.05 * m[0]) * rng.normal(size=ns), 0, 1)


def _run(engine, rng, s, n, ns):
    trace = []
    for _ in range(n):
        r = engine.tick(s)
        trace.append((r.action.copy(), r.prediction.copy(), r.error, r.region, r.regions, r.epsilon,
                      r.explored, r.m_max))
        s = _plant(r.action, rng, ns)
    return trace, s


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x[0], y[0])
        np.testing.assert_array_equal(x[1], y[1])
        assert x[2:] == y[2:]


@pytest.mark.parametrize("kind,ns,extra", [
    ("light", 1, {}),
    ("half_fin", 3, {"model": "linear"}),
    ("generic", 2, {"actions": [0.0, 0.5, 1.0], "activation": "idle", "max_regions": 4}),
    ("light", 1, {"action_value": "cumulative", "value_rate": 0.25, "reward_rounding": 1e-4, "initial_error": 0.0,
                  "quality_decay_rule": "constant", "child_value": "inherit", "cap_value": "learnt",
                  "cut_search": "random"}),
])
def test_round_trip_continues_bit_for_bit(kind, ns, extra):
    params = {**DEFAULTS_BY_KIND[kind], **extra}
    rng_a = np.random.default_rng(9)
    a = CBLAEngine(n_sensors=ns, n_actions=1, seed=3, **params)
    _, s = _run(a, rng_a, np.full(ns, 0.2), 700, ns)
    meta, arrays = a.get_state()
    meta = json.loads(json.dumps(meta))                      # JSON-compatible, no pickle
    np.savez("/tmp/_cbla_state_test.npz", **arrays)
    with np.load("/tmp/_cbla_state_test.npz", allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    b = CBLAEngine.from_state(meta, arrays)
    rng_b = np.random.default_rng(0)
    rng_b.bit_generator.state = rng_a.bit_generator.state
    tail_a, _ = _run(a, rng_a, s, 800, ns)
    tail_b, _ = _run(b, rng_b, s, 800, ns)
    _same(tail_a, tail_b)
    assert a.regions()[0].n_exemplars == b.regions()[0].n_exemplars


def test_state_of_a_fresh_engine_and_unknown_version():
    e = CBLAEngine(n_sensors=1, seed=1)
    meta, arrays = e.get_state()
    e2 = CBLAEngine.from_state(json.loads(json.dumps(meta)), arrays)
    np.testing.assert_array_equal(e.tick([0.5]).action, e2.tick([0.5]).action)
    with pytest.raises(ValueError, match="state version"):
        CBLAEngine.from_state({**meta, "version": 99}, arrays)


def test_same_seed_same_trace_different_seed_different_trace():
    def trace(seed):
        e = CBLAEngine(n_sensors=1, seed=seed, **DEFAULTS_BY_KIND["light"])
        return _run(e, np.random.default_rng(0), np.array([0.2]), 300, 1)[0]

    _same(trace(5), trace(5))
    assert not all(np.array_equal(x[0], y[0]) for x, y in zip(trace(5), trace(6)))


def test_named_scikit_learn_model_runs_and_round_trips():
    params = {"model": "Ridge", "split_threshold": 30, "max_exemplars": 60}
    rng_a = np.random.default_rng(2)
    a = CBLAEngine(n_sensors=1, seed=4, **params)
    _, s = _run(a, rng_a, np.array([0.2]), 150, 1)
    assert len(a.regions()) >= 2
    meta, arrays = a.get_state()
    b = CBLAEngine.from_state(json.loads(json.dumps(meta)), arrays)
    rng_b = np.random.default_rng(0)
    rng_b.bit_generator.state = rng_a.bit_generator.state
    _same(_run(a, rng_a, s, 60, 1)[0], _run(b, rng_b, s, 60, 1)[0])
