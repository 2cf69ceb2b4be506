"""Parameters: stored as given, validated at start with messages naming the parameter."""

import numpy as np
import pytest

from sculptor.cbla import DEFAULTS, DEFAULTS_BY_KIND, CBLAEngine, ParameterError, validate_params


def test_get_params_returns_exactly_what_was_given():
    e = CBLAEngine(n_sensors=2, n_actions=1, seed=4, split_threshold=70, action_range=(0, 1))
    assert e.get_params() == {"n_sensors": 2, "n_actions": 1, "seed": 4, "split_threshold": 70,
                              "action_range": (0, 1)}
    e.set_params(split_threshold=80)
    assert e.get_params()["split_threshold"] == 80
    e.tick([0.1, 0.2])
    with pytest.raises(ParameterError, match="after the engine started"):
        e.set_params(split_threshold=90)


def test_defaults_by_kind_use_only_contract_names():
    assert set(DEFAULTS_BY_KIND) == {"light", "half_fin", "reflex", "generic"}
    for kind, params in DEFAULTS_BY_KIND.items():
        assert set(params) == set(DEFAULTS)
        validate_params(params, n_sensors=3, n_actions=1)
    assert DEFAULTS_BY_KIND["light"]["split_threshold"] == 70
    assert DEFAULTS_BY_KIND["half_fin"]["kga_offset"] == 2
    assert DEFAULTS_BY_KIND["reflex"]["mean_error_threshold"] == 0.04


@pytest.mark.parametrize("params,match", [
    ({"split_threshold": 0}, "'split_threshold' = 0: expected an integer at least 1"),
    ({"exploration": "greedy"}, "'exploration' = 'greedy': expected 'adaptive' or 'fixed'"),
    ({"epsilon": 1.5}, "'epsilon' = 1.5: expected a number between 0 and 1"),
    ({"split_treshold": 3}, "unknown CBLA parameter 'split_treshold'; did you mean 'split_threshold'"),
    ({"action_range": (1, 0)}, "'action_range'"),
    ({"actions": []}, "'actions'"),
    ({"sigmoid_b": 0}, "'sigmoid_b'"),
    ({"q_min": 0.01, "q_max": 0.0}, "'q_min'"),
    ({"model": "NoSuchRegressor"}, "'model' = 'NoSuchRegressor'"),
    ({"max_exemplars": 3}, "'max_exemplars'"),
    ({"lasso_alpha": float("nan")}, "'lasso_alpha'"),
])
def test_bad_parameters_are_named_when_the_engine_starts(params, match):
    e = CBLAEngine(n_sensors=1, seed=0, **params)  # storing never fails
    with pytest.raises(ParameterError, match=match):
        e.tick([0.5])


def test_bad_sensor_input_and_seed():
    e = CBLAEngine(n_sensors=2, seed=0)
    with pytest.raises(ValueError, match="expected 2 sensor value"):
        e.tick([0.1])
    with pytest.raises(ValueError, match="finite"):
        e.tick([0.1, np.nan])
    with pytest.raises(ParameterError, match="'seed'"):
        CBLAEngine(n_sensors=1, seed=-1).tick([0.1])
    with pytest.raises(ParameterError, match="'n_sensors'"):
        CBLAEngine(n_sensors=0).tick([])
