"""CBLA parameters in the graph: every contract name, kind defaults from the
facts table, the language's structured forms, profiles, and the same
verdict as the engine's at both ends of every parameter's range."""

import dataclasses
from pathlib import Path

import pytest

from sculptor.backends.sim import SimBackend
from sculptor.cbla import DEFAULTS, DEFAULTS_BY_KIND, CBLAEngine, ParameterError, validate_params
from sculptor.lang import compile_file, compile_source
from sculptor.runtime import PlanError, Runtime
from tests.param_probes import ALL_PROBES

ROOT = Path(__file__).resolve().parents[2]

HEAD = """
board b { }
ambient_light als { }
high_power_led led { }
led_driver drv { drives = led }
"""


def node_cbla(body: str, kind: str = "light", profile: str | None = None, extra: str = "") -> dict:
    src = HEAD + f"node n : {kind} {{ output = drv  inputs = [als]  cbla {{ {body} }} }}\n" + extra
    r = compile_source(src, "t.sculpt", profile=profile)
    assert r.ok, [d.message for d in r.diagnostics]
    return r.graph.node("n").cbla


def test_every_contract_name_is_materialised_exactly():
    assert set(node_cbla("")) == set(DEFAULTS)


@pytest.mark.parametrize("kind,expect", [
    ("light", dict(split_threshold=70, split_lock_count=20, reward_smoothing=3, kga_window=2, kga_offset=4,
                   rel_window=75, sigmoid_b=0.01, sigmoid_c=15.0, sigmoid_d=0.9, model="lasso", lasso_alpha=0.02)),
    ("half_fin", dict(split_threshold=16, split_lock_count=3, reward_smoothing=1, kga_window=1, kga_offset=2,
                      rel_window=10, sigmoid_b=0.05, sigmoid_c=7.5, sigmoid_d=0.9)),
    ("reflex", dict(split_threshold=100, mean_error_threshold=0.04, reward_smoothing=10, kga_offset=5,
                    rel_window=150, sigmoid_b=0.005, sigmoid_d=0.99)),
    ("generic", dict(split_threshold=40, split_threshold_growth=1.0, split_quality=0.0, kga_window=10,
                     kga_offset=30, rel_window=15, sigmoid_b=1e-5, sigmoid_c=20.0, model="linear")),
])
def test_kind_defaults_follow_the_facts_table(kind, expect):
    got = node_cbla("", kind=kind)
    for key, value in expect.items():
        assert got[key] == value, key


def test_structured_forms_and_aliases():
    p = node_cbla("model = lasso(0.05)  exploration = adaptive(eps_min = 0.02, eps_max = 0.5)  "
                  "actions = range(0.1, 0.9, count = 20)  activation = sigmoid(b = 0.02, k = 0.3)  W = 30  nu = 0.0002  tau1 = 50")
    assert (p["model"], p["lasso_alpha"]) == ("lasso", 0.05)
    assert (p["exploration"], p["eps_min"], p["eps_max"]) == ("adaptive", 0.02, 0.5)
    assert (p["actions"], p["action_range"], p["n_candidates"]) == (None, (0.1, 0.9), 20)
    assert (p["activation"], p["sigmoid_b"], p["sigmoid_k"], p["sigmoid_c"], p["sigmoid_d"]) == ("sigmoid", 0.02, 0.3, None, None)
    assert (p["rel_window"], p["sensitivity"], p["split_threshold"]) == (30, 0.0002, 50)


def test_idle_form_with_its_change_threshold():
    p = node_cbla("activation = idle(enter = 1, exit = 20, change = 5, min_active = 10)")
    assert (p["activation"], p["idle_enter_threshold"], p["idle_exit_threshold"]) == ("idle", 1, 20)
    assert (p["idle_change_threshold"], p["idle_min_active"]) == (5, 10)
    assert node_cbla("", kind="half_fin")["idle_change_threshold"] == 30.0  # the kind's exit threshold


def test_discrete_actions_and_percent():
    p = node_cbla("actions = [0, 50 %, 1]  exploration = fixed(10 %)")
    assert p["actions"] == (0.0, 0.5, 1.0)
    assert (p["exploration"], p["epsilon"]) == ("fixed", 0.1)


def test_profile_overrides_node_and_kind_section():
    extra = "profile low { sensitivity = 0.00025  light { rel_window = 70 } }"
    p = node_cbla("nu = 0.0001", profile="low", extra=extra)
    assert p["sensitivity"] == 0.00025 and p["rel_window"] == 70
    assert node_cbla("nu = 0.0001", extra=extra)["sensitivity"] == 0.0001


def test_testbed_profiles_set_nu_on_every_node(monkeypatch):
    monkeypatch.chdir(ROOT)
    for profile, nu in (("low_sensitivity", 0.00025), ("high_sensitivity", 0.00015)):
        g = compile_file("examples/testbed.sculpt", profile=profile).graph
        assert {n.cbla["sensitivity"] for n in g.nodes} == {nu}
        assert g.profile == profile


def test_engine_validator_accepts_every_compiled_node(monkeypatch):
    monkeypatch.chdir(ROOT)
    for example in ("single_light", "multi_node", "testbed"):
        g = compile_file(f"examples/{example}.sculpt").graph
        for n in g.nodes:
            if n.cbla is not None:
                validate_params(n.cbla, n_sensors=max(1, len(n.sensors)), n_actions=1)


def _source(overrides: dict) -> str:
    """A light node whose cbla block sets ``overrides`` (a None is not written: the language clears it)."""
    lines = "  ".join(f"{k} = {_literal(v)}" for k, v in overrides.items() if v is not None)
    return HEAD + f"node n : light {{ output = drv  inputs = [als]  cbla {{ {lines} }} }}\n"


def _literal(value) -> str:
    return value if isinstance(value, str) else repr(value)


def _engine_verdict(params: dict) -> str | None:
    """None when the engine starts with ``params``, else its message."""
    try:
        CBLAEngine(n_sensors=1, n_actions=1, seed=0, **params).tick([0.5])
    except ParameterError as exc:
        return str(exc)
    return None


@pytest.mark.parametrize("probe", ALL_PROBES, ids=str)
def test_the_compiler_and_the_engine_judge_each_end_of_each_range_alike(probe):
    """At and just beyond both ends of every declared range, what `validate` accepts is what the
    engine starts with, and the compiled parameters are the kind's defaults with the probe's values."""
    expected = {**DEFAULTS_BY_KIND["light"], **probe.overrides}
    result = compile_source(_source(probe.overrides), "t.sculpt")
    refused_by_engine = _engine_verdict(expected)
    assert result.ok == (refused_by_engine is None), (
        [d.message for d in result.diagnostics] if not result.ok else refused_by_engine)
    assert result.ok == probe.inside, [d.message for d in result.diagnostics]
    if result.ok:
        assert result.graph.node("n").cbla == expected
    else:
        assert [d.code for d in result.diagnostics if d.is_error] == ["E307"]
        assert f"'{probe.name}'" in refused_by_engine


@pytest.mark.parametrize("source, word", [
    ("exploration = greedy", "exploration"), ("activation = sleepy", "activation"), ("model = ridge", "model"),
    ("actions = 1..0", "action_range"), ("actions = []", "actions"), ("idle_action = -0.5", "idle_action"),
    ("activation = sigmoid(b = 0.5, d = 0.4)", "sigmoid_d"), ("q_min = 0.004", "q_min"),
    ("activation = idle(enter = 30, exit = 20)", "idle enter threshold"), ("sigmoid_k = 0", "sigmoid_k"),
    ("activation = sigmoid(k = 1, c = 2)", "either k or c and d"),
])
def test_values_outside_the_table_are_refused_with_the_parameter_named(source, word):
    result = compile_source(_source({}).replace("cbla {  }", f"cbla {{ {source} }}"), "t.sculpt")
    messages = [d.message for d in result.diagnostics if d.is_error]
    assert len(messages) == 1 and (word in messages[0] or word.replace("_", " ") in messages[0]), messages


@pytest.mark.parametrize("kind", ["light", "half_fin", "reflex", "generic"])
def test_sensitivity_zero_is_refused_by_the_compiler_the_engine_and_the_runtime(kind):
    """nu = 0 validated and then divided by zero in the run's first learning tick (activation.py)."""
    result = compile_source(HEAD + f"node n : {kind} {{ output = drv  inputs = [als]  cbla {{ nu = 0 }} }}\n", "t.sculpt")
    assert [d.code for d in result.diagnostics] == ["E307"] and "'sensitivity'" in result.diagnostics[0].message
    assert "'sensitivity'" in _engine_verdict({**DEFAULTS_BY_KIND[kind], "sensitivity": 0.0})
    graph = compile_source(HEAD + f"node n : {kind} {{ output = drv  inputs = [als] }}\n", "t.sculpt").graph
    broken = dataclasses.replace(graph, nodes=tuple(dataclasses.replace(n, cbla={**n.cbla, "sensitivity": 0.0})
                                                    for n in graph.nodes))
    with pytest.raises(PlanError, match="'sensitivity'"):
        Runtime(broken, SimBackend())


def test_the_action_value_rule_and_the_original_engines_options():
    p = node_cbla("action_value = cumulative(rate = 0.5)  child_value = inherit  quality_decay_rule = constant  "
                  "cap_value = learnt  initial_error = 0  reward_rounding = 0.01 / 4095")
    assert (p["action_value"], p["value_rate"], p["child_value"]) == ("cumulative", 0.5, "inherit")
    assert (p["quality_decay_rule"], p["cap_value"], p["initial_error"]) == ("constant", "learnt", 0)
    assert p["reward_rounding"] == pytest.approx(0.01 / 4095)
    p = node_cbla("action_value = mean(5)")
    assert (p["action_value"], p["reward_smoothing"]) == ("mean", 5)
    defaults = node_cbla("")
    assert (defaults["action_value"], defaults["child_value"], defaults["quality_decay_rule"],
            defaults["cap_value"], defaults["reward_rounding"]) == ("mean", "zero", "compounding", "best", None)


def test_range_with_a_step_is_the_discrete_grid():
    p = node_cbla("actions = range(0, 1, step = 0.01)")
    assert len(p["actions"]) == 101 and p["actions"][:3] == (0.0, 0.01, 0.02) and p["actions"][-1] == 1.0
    assert node_cbla("actions = range(0.2, 1, step = 0.2)")["actions"] == pytest.approx((0.2, 0.4, 0.6, 0.8, 1.0))


@pytest.mark.parametrize("body, col, message", [
    ("action_value = cumulative(rate = -1)", 43, "'value_rate' must be at least 0"),
    ("action_value = mean(0)", 30, "'reward_smoothing' must be at least 1"),
    ("action_value = sum(3)", 25, "'action_value' must be one of mean, cumulative"),
    ("child_value = half", 24, "'child_value' must be one of zero, inherit"),
    ("reward_rounding = 0", 28, "'reward_rounding' must be greater than 0"),
    ("actions = range(0, 1, step = 0.3)", 39, "step 0.3 does not divide 0..1"),
    ("actions = range(0, 1, count = 5, step = 0.25)", 20, "either count or step"),
])
def test_bad_rules_and_grids_are_refused_at_their_position(body, col, message):
    src = HEAD + "node n : light { output = drv  inputs = [als]\n  cbla { " + body + " } }\n"
    result = compile_source(src, "t.sculpt")
    errors = [d for d in result.diagnostics if d.is_error]
    assert len(errors) == 1 and message in errors[0].message, [d.message for d in errors]
    assert (errors[0].span.line, errors[0].span.col) == (7, col)
