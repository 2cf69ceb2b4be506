"""The parameter table's bounds are where the engine can run: a run at each end of every range does not crash.

The probes (tests/param_probes.py) sit at each closed end and a hair inside
each open one. Each is run twice: by the engine alone on the thesis 5.1
light plant, long enough to split regions, and as one node of a generated
sculpture compiled and simulated end to end.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sculptor.backends.sim import SimBackend
from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.params import ALIASES, BY_NAME, FORMS, PARAMETERS, RULES, ParameterError, validate_params
from sculptor.cbla.toy_plants import LightPlant
from sculptor.lang import compile_source
from sculptor.runtime import ListSink, simulate
from tests.param_probes import ALL_PROBES

INSIDE = [p for p in ALL_PROBES if p.inside]
#: Splits early and often, so the split and merge paths run at every probe.
EAGER = {"split_threshold": 20, "split_quality": 0.0, "mean_error_threshold": 0.0, "activation": "none"}


def test_the_eager_parameters_split_on_the_light_plant():
    """The base the probes run on does split, so every probe runs the split and merge paths too."""
    assert _run({}).splits_ > 0


def _run(overrides: dict) -> CBLAEngine:
    """800 ticks of an engine with ``overrides`` on the light plant, every result checked."""
    engine = CBLAEngine(n_sensors=1, seed=3, **{**DEFAULTS_BY_KIND["light"], **EAGER, **overrides})
    plant = LightPlant(seed=3)
    sensors = plant.initial()
    for _ in range(800):
        result = engine.tick(sensors)
        assert 0.0 <= float(result.action[0]) <= 1.0 and 0.0 <= result.m_max <= 1.0
        assert math.isfinite(result.action_value) and np.isfinite(result.prediction).all()
        sensors = plant.step(result.action)
    return engine


@pytest.mark.parametrize("probe", INSIDE, ids=str)
def test_the_engine_runs_at_each_end_of_each_range(probe):
    _run(probe.overrides)


def test_a_sculpture_with_a_node_at_each_end_compiles_and_runs():
    """Every probe a node of its own, compiled from .sculpt text and simulated for 100 ticks of each."""
    parts = ["board b { }"]
    for i, probe in enumerate(INSIDE):
        settings = {"split_threshold": 20, "split_quality": 0, **probe.overrides}
        block = "  ".join(f"{k} = {v if isinstance(v, str) else repr(v)}" for k, v in settings.items() if v is not None)
        parts.append(f"ambient_light als{i} {{ }}\nhigh_power_led led{i} {{ }}\nled_driver drv{i} {{ drives = led{i} }}\n"
                     f"node n{i} : light {{ output = drv{i}  inputs = [als{i}]  period = 0.1 s  samples = 2  "
                     f"cbla {{ {block} }} }}")
    result = compile_source("\n".join(parts), "ends.sculpt")
    assert result.ok, [d.message for d in result.diagnostics][:5]
    sink = ListSink()
    summary = simulate(result.graph, SimBackend(), steps=100, seed=5, sink=sink)
    assert summary.node_ticks == 100 * len(INSIDE) == len(sink.records)
    assert all(0.0 <= r.output <= 1.0 for r in sink.records)


def test_every_kind_default_is_valid_and_every_name_resolves():
    for kind, params in DEFAULTS_BY_KIND.items():
        validate_params(params, n_sensors=1, n_actions=1)
    assert len(BY_NAME) == len(PARAMETERS)
    assert not set(ALIASES) & set(BY_NAME)
    assert {param for f in FORMS for _, param in f.options} <= set(BY_NAME)
    assert {f.parameter for f in FORMS} <= {p.name for p in PARAMETERS if p.type in ("choice", "model")}
    assert {rule.name for rule in RULES} <= set(BY_NAME)


@pytest.mark.parametrize("param", [p for p in PARAMETERS if p.why], ids=lambda p: p.name)
def test_the_reason_for_a_bound_is_in_the_engine_message(param):
    probe = next(p for p in ALL_PROBES if p.name == param.name and not p.inside)
    with pytest.raises(ParameterError) as refused:
        validate_params({**DEFAULTS_BY_KIND["light"], **probe.overrides}, n_sensors=1, n_actions=1)
    assert param.why in str(refused.value)
