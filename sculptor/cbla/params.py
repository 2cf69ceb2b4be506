"""Engine parameters: defaults per node kind and their validation.

The names are the contract shared with the `.sculpt` language and the
compiler (docs/contracts.md, "CBLA engine"); the numbers come from the
original system (reference facts file). Validation lives here, apart from the
engine, so the compiler can reuse it to report bad values early.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping, Sequence
from typing import Any

#: Defaults of the "generic" column of the original system's table.
DEFAULTS: dict[str, Any] = {
    "model": "linear",
    "lasso_alpha": 0.02,
    "max_exemplars": 500,
    "split_threshold": 40,
    "split_threshold_growth": 1.0,
    "mean_error_threshold": 0.0,
    "split_quality": 0.0,
    "split_quality_decay": 1.0,
    "split_lock_count": 1,
    "zoom_candidates": 5,
    "zoom_rounds": 4,
    "kga_window": 10,
    "kga_offset": 30,
    "reward_smoothing": 1,
    "exploration": "adaptive",
    "epsilon": 0.3,
    "eps_min": 0.01,
    "eps_max": 0.4,
    "q_min": -0.03,
    "q_max": 0.004,
    "actions": None,
    "action_range": (0.0, 1.0),
    "n_candidates": 100,
    "activation": "none",
    "idle_enter_threshold": 1.5,
    "idle_exit_threshold": 20.0,
    "idle_change_threshold": 20.0,
    "idle_min_active": 20,
    "idle_window": 60,
    "idle_probability": 0.9,
    "idle_action": None,
    "sigmoid_b": 1e-5,
    "sigmoid_k": None,
    "sigmoid_c": 20.0,
    "sigmoid_d": 0.9,
    "rel_window": 15,
    "sensitivity": 0.00015,
    "merge_tolerance": 0.01,
    "max_regions": 32,
}


def _kind(**overrides: Any) -> dict[str, Any]:
    params = dict(DEFAULTS)
    params.update(overrides)
    return params


#: Defaults per node kind of the test bed (facts file), for the compiler.
DEFAULTS_BY_KIND: dict[str, dict[str, Any]] = {
    "generic": dict(DEFAULTS),
    "light": _kind(
        model="lasso", split_threshold=70, split_threshold_growth=1.2,
        split_lock_count=20, split_quality=0.3, split_quality_decay=0.9,
        mean_error_threshold=0.02, reward_smoothing=3, kga_window=2,
        kga_offset=4, rel_window=75, activation="sigmoid", sigmoid_b=0.01,
        sigmoid_c=15.0, sigmoid_d=0.90, idle_exit_threshold=20.0,
        idle_change_threshold=20.0, idle_min_active=20, idle_window=60,
    ),
    "half_fin": _kind(
        model="lasso", split_threshold=16, split_threshold_growth=1.2,
        split_lock_count=3, split_quality=0.3, split_quality_decay=0.9,
        mean_error_threshold=0.02, reward_smoothing=1, kga_window=1,
        kga_offset=2, rel_window=10, activation="sigmoid", sigmoid_b=0.05,
        sigmoid_c=7.5, sigmoid_d=0.90, idle_exit_threshold=30.0,
        idle_change_threshold=30.0, idle_min_active=5, idle_window=15,
    ),
    "reflex": _kind(
        model="lasso", split_threshold=100, split_threshold_growth=1.2,
        split_lock_count=20, split_quality=0.3, split_quality_decay=0.9,
        mean_error_threshold=0.04, reward_smoothing=10, kga_window=2,
        kga_offset=5, rel_window=150, activation="sigmoid", sigmoid_b=0.005,
        sigmoid_c=10.0, sigmoid_d=0.99, idle_exit_threshold=25.0,
        idle_change_threshold=25.0, idle_min_active=30, idle_window=100,
    ),
}

_CHOICES = {
    "exploration": ("adaptive", "fixed"),
    "activation": ("none", "idle", "sigmoid"),
}
_POSITIVE_INTS = (
    "max_exemplars", "split_threshold", "zoom_candidates", "zoom_rounds",
    "kga_window", "reward_smoothing", "n_candidates", "idle_window",
    "rel_window", "max_regions",
)
_NON_NEGATIVE_INTS = ("kga_offset", "split_lock_count", "idle_min_active")
_NON_NEGATIVE = (
    "lasso_alpha", "mean_error_threshold", "split_quality", "sensitivity",
    "merge_tolerance", "idle_enter_threshold", "idle_exit_threshold", "idle_change_threshold",
)
_FRACTIONS = ("epsilon", "eps_min", "eps_max", "idle_probability", "split_quality_decay")


class ParameterError(ValueError):
    """A bad engine parameter; the message names it and says what is allowed."""


def _fail(name: str, value: Any, expected: str) -> None:
    raise ParameterError(f"CBLA parameter '{name}' = {value!r}: expected {expected}")


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def validate_params(params: Mapping[str, Any], n_sensors: int, n_actions: int) -> None:
    """Check every engine parameter; raise :class:`ParameterError` naming the first bad one.

    Unknown names are refused with the closest known name as a hint.
    """
    if not _is_int(n_sensors) or n_sensors < 1:
        _fail("n_sensors", n_sensors, "an integer >= 1")
    if not _is_int(n_actions) or n_actions < 1:
        _fail("n_actions", n_actions, "an integer >= 1")
    for name in params:
        if name not in DEFAULTS:
            close = difflib.get_close_matches(name, DEFAULTS, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ParameterError(f"unknown CBLA parameter '{name}'{hint}")
    p = {**DEFAULTS, **params}
    for name, allowed in _CHOICES.items():
        if p[name] not in allowed:
            _fail(name, p[name], " or ".join(repr(a) for a in allowed))
    if not isinstance(p["model"], str) or not p["model"]:
        _fail("model", p["model"], "'linear', 'lasso' or a scikit-learn regressor name")
    for name in _POSITIVE_INTS:
        if not _is_int(p[name]) or p[name] < 1:
            _fail(name, p[name], "an integer >= 1")
    for name in _NON_NEGATIVE_INTS:
        if not _is_int(p[name]) or p[name] < 0:
            _fail(name, p[name], "an integer >= 0")
    for name in _NON_NEGATIVE:
        if not _is_number(p[name]) or p[name] < 0:
            _fail(name, p[name], "a number >= 0")
    for name in _FRACTIONS:
        if not _is_number(p[name]) or not 0 <= p[name] <= 1:
            _fail(name, p[name], "a number in [0, 1]")
    if not _is_number(p["split_threshold_growth"]) or p["split_threshold_growth"] < 1:
        _fail("split_threshold_growth", p["split_threshold_growth"], "a number >= 1")
    if p["zoom_candidates"] < 3:
        _fail("zoom_candidates", p["zoom_candidates"], "an integer >= 3 (thesis 3.1.5: k > 3 is advised)")
    if p["eps_min"] > p["eps_max"]:
        _fail("eps_min", p["eps_min"], f"at most eps_max ({p['eps_max']})")
    for name in ("q_min", "q_max"):
        if not _is_number(p[name]):
            _fail(name, p[name], "a finite number")
    if p["q_min"] >= p["q_max"]:
        _fail("q_min", p["q_min"], f"less than q_max ({p['q_max']})")
    if p["max_exemplars"] < n_sensors + n_actions + 2:
        _fail("max_exemplars", p["max_exemplars"],
              f"at least {n_sensors + n_actions + 2} (two more than the SM dimensions)")
    if p["max_regions"] < 1:
        _fail("max_regions", p["max_regions"], "an integer >= 1")
    _validate_actions(p, n_actions)
    _validate_sigmoid(p)


def _validate_actions(p: Mapping[str, Any], n_actions: int) -> None:
    rng = p["action_range"]
    if (not isinstance(rng, Sequence) or isinstance(rng, str) or len(rng) != 2
            or not all(_is_number(v) for v in rng) or not rng[0] < rng[1]):
        _fail("action_range", rng, "a pair (lo, hi) of numbers with lo < hi")
    actions = p["actions"]
    if actions is not None:
        if not isinstance(actions, Sequence) or isinstance(actions, str) or len(actions) == 0:
            _fail("actions", actions, "a non-empty list of actions, or None for a sampled range")
        for a in actions:
            vec = [a] if _is_number(a) else a
            if (not isinstance(vec, Sequence) or len(vec) != n_actions
                    or not all(_is_number(v) for v in vec)):
                _fail("actions", actions, f"each action a number or a list of {n_actions} numbers")
    idle = p["idle_action"]
    if idle is not None:
        vec = [idle] if _is_number(idle) else idle
        if not isinstance(vec, Sequence) or len(vec) != n_actions or not all(_is_number(v) for v in vec):
            _fail("idle_action", idle, f"None (the least-power action) or {n_actions} number(s)")


def _validate_sigmoid(p: Mapping[str, Any]) -> None:
    b = p["sigmoid_b"]
    if not _is_number(b) or not 0 < b < 1:
        _fail("sigmoid_b", b, "a number strictly between 0 and 1 (eq. 3.6b)")
    if p["sigmoid_k"] is not None:
        if not _is_number(p["sigmoid_k"]) or p["sigmoid_k"] <= 0:
            _fail("sigmoid_k", p["sigmoid_k"], "a number > 0 (eq. 3.6a), or None to derive it from sigmoid_c, sigmoid_d")
        return
    c, d = p["sigmoid_c"], p["sigmoid_d"]
    if not _is_number(c) or c <= 0:
        _fail("sigmoid_c", c, "a number > 0")
    if not _is_number(d) or not b < d < 1:
        _fail("sigmoid_d", d, f"a number between sigmoid_b ({b}) and 1")


def sigmoid_k(p: Mapping[str, Any]) -> float:
    """Steepness k of eq. 3.6a, given directly or derived so the cap is d at relative value c."""
    if p["sigmoid_k"] is not None:
        return float(p["sigmoid_k"])
    a = math.log(1.0 / p["sigmoid_b"] - 1.0)
    return (a - math.log(1.0 / p["sigmoid_d"] - 1.0)) / p["sigmoid_c"]
