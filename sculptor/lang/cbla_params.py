"""CBLA engine parameters: defaults per node kind and the language's forms.

Every parameter of thesis chapter 3 has a name (exactly the names of
docs/contracts.md "CBLA engine") and a default for each node kind (the
test bed's values, original-system-facts.md). The language also offers the
structured forms `model = lasso(0.02)`, `exploration = adaptive(...)`,
`actions = range(0, 1, count = 100)` and `activation = sigmoid(b, c, d)`,
and the thesis symbols as aliases (tau1, tau2, delta, tau, W, nu).
"""

from __future__ import annotations

import math
from typing import Any

from sculptor.cbla.params import DEFAULTS_BY_KIND
from sculptor.lang.diagnostics import did_you_mean
from sculptor.lang.model import RProp
from sculptor.lang.options import Opt, OptionError, coerce
from sculptor.lang.values import CallVal, ListVal, RangeVal, RefVal, Value

_INT1 = dict(lo=1)

SPECS: dict[str, Opt] = {o.name: o for o in (
    Opt("lasso_alpha", "number", lo=0, lo_open=True),
    Opt("max_exemplars", "int", **_INT1),
    Opt("split_threshold", "int", **_INT1),                               # tau1, eq. 3.3
    Opt("split_threshold_growth", "number", lo=1),
    Opt("mean_error_threshold", "number", lo=0),                          # tau2, eq. 3.4
    Opt("split_quality", "number", lo=0),                                 # eq. 3.5
    Opt("split_quality_decay", "number", lo=0, hi=1, lo_open=True),
    Opt("split_lock_count", "int", lo=0),
    Opt("zoom_candidates", "int", lo=3, lo_open=True),
    Opt("zoom_rounds", "int", **_INT1),
    Opt("kga_window", "int", **_INT1),                                    # delta
    Opt("kga_offset", "int", lo=0),                                       # tau
    Opt("reward_smoothing", "int", **_INT1),
    Opt("exploration", "choice", choices=("fixed", "adaptive")),
    Opt("epsilon", "level", lo=0, hi=1),
    Opt("eps_min", "level", lo=0, hi=1),                                  # eq. 3.1
    Opt("eps_max", "level", lo=0, hi=1),
    Opt("q_min", "number"),
    Opt("q_max", "number"),
    Opt("action_range", "range"),
    Opt("n_candidates", "int", **_INT1),
    Opt("activation", "choice", choices=("none", "idle", "sigmoid")),
    Opt("idle_enter_threshold", "number", lo=0),
    Opt("idle_exit_threshold", "number", lo=0),
    Opt("idle_change_threshold", "number", lo=0),
    Opt("idle_min_active", "int", lo=0),
    Opt("idle_window", "int", **_INT1),
    Opt("idle_probability", "level", lo=0, hi=1),
    Opt("idle_action", "level", lo=0, hi=1),
    Opt("sigmoid_b", "number", lo=0, hi=1, lo_open=True, hi_open=True),   # eq. 3.6b
    Opt("sigmoid_k", "number", lo=0, lo_open=True),                       # eq. 3.6a
    Opt("sigmoid_c", "number", lo=0, lo_open=True),
    Opt("sigmoid_d", "number", lo=0, hi=1, lo_open=True, hi_open=True),
    Opt("rel_window", "int", **_INT1),                                    # W, eq. 3.7-3.8
    Opt("sensitivity", "number", lo=0, lo_open=True),                     # nu, eq. 3.9
    Opt("merge_tolerance", "number", lo=0),
    Opt("max_regions", "int", **_INT1),
)}

ALIASES = {"tau1": "split_threshold", "tau2": "mean_error_threshold", "delta": "kga_window",
           "tau": "kga_offset", "W": "rel_window", "nu": "sensitivity"}

STRUCTURED = ("model", "actions", "exploration", "activation")

#: every parameter name the language accepts in a cbla block or profile
NAMES = tuple(sorted(set(SPECS) | set(ALIASES) | set(STRUCTURED)))

#: loop period (s) and samples averaged per step, per node kind
TIMING = {"light": (1.0, 15), "half_fin": (5.0, 20), "reflex": (0.5, 5), "generic": (5.0, 30)}


def defaults(kind: str) -> dict[str, Any]:
    """Every CBLA parameter with its default for node kind `kind` (the engine's own table)."""
    return dict(DEFAULTS_BY_KIND[kind])


def sigmoid_k(b: float, c: float, d: float) -> float:
    """k with m_max = b at rel = 0 and d at rel = c (eq. 3.6; a = ln(1/b - 1))."""
    return (math.log(1 / b - 1) - math.log(1 / d - 1)) / c


class Params:
    """Applies cbla-block and profile settings on top of a kind's defaults."""

    def __init__(self, kind: str):
        self.values = defaults(kind)
        self.spans: dict[str, Any] = {}

    def set(self, key: str, value: Any, span) -> None:
        self.values[key] = value
        self.spans[key] = span

    def apply(self, prop: RProp) -> None:
        key = ALIASES.get(prop.key, prop.key)
        v = prop.value
        if key in STRUCTURED:
            getattr(self, f"_{key}")(v)
        elif key in SPECS:
            self.set(key, coerce(SPECS[key], v), v.span)
        else:
            raise OptionError("E209", f"'{prop.key}' is not a CBLA parameter.",
                              ("See docs/language.md for the parameter names." + did_you_mean(prop.key, NAMES)), prop.key_span)

    def _call(self, v: Value, allowed: tuple[str, ...], what: str) -> tuple[str, CallVal | None]:
        if isinstance(v, RefVal) and len(v.parts) == 1 and v.parts[0] in allowed:
            return v.parts[0], None
        if isinstance(v, CallVal) and v.name in allowed:
            return v.name, v
        word = v.dotted if isinstance(v, RefVal) else v.name if isinstance(v, CallVal) else None
        raise OptionError("E307", f"'{what}' must be one of {', '.join(allowed)}.",
                          f"Write e.g. {what} = {allowed[-1]}(...)." + (did_you_mean(word, allowed) if word else ""), v.span)

    def _kwargs(self, call: CallVal, names: tuple[str, ...], what: str) -> None:
        if len(call.args) > len(names):
            raise OptionError("E311", f"{call.name}() takes at most {len(names)} values here.",
                              f"Name them: {', '.join(names)}.", call.span)
        given = dict(zip(names, call.args))
        for k, val in call.kwargs.items():
            canonical = ALIASES.get(k, k)
            full = canonical if canonical in names else f"{what}_{k}" if f"{what}_{k}" in names else None
            if full is None:
                raise OptionError("E209", f"{call.name}() has no option '{k}'.",
                                  f"Its options are: {', '.join(n.removeprefix(what + '_') for n in names)}."
                                  + did_you_mean(k, [n.removeprefix(what + "_") for n in names]), val.span)
            given[full] = val
        for k, val in given.items():
            self.set(k, coerce(SPECS[k], val), val.span)

    def _model(self, v: Value) -> None:
        name, call = self._call(v, ("linear", "lasso"), "model")
        self.set("model", name, v.span)
        if call is not None:
            if name == "linear" and (call.args or call.kwargs):
                raise OptionError("E311", "linear() takes no values.", "Write model = linear.", call.span)
            if name == "lasso":
                self._kwargs(call, ("lasso_alpha",), "lasso")
                if "alpha" in call.kwargs:
                    self.set("lasso_alpha", coerce(SPECS["lasso_alpha"], call.kwargs["alpha"]), call.span)

    def _exploration(self, v: Value) -> None:
        name, call = self._call(v, ("fixed", "adaptive"), "exploration")
        self.set("exploration", name, v.span)
        if call is not None:
            self._kwargs(call, ("epsilon",) if name == "fixed" else ("eps_min", "eps_max", "q_min", "q_max"), "exploration")

    def _activation(self, v: Value) -> None:
        name, call = self._call(v, ("none", "idle", "sigmoid"), "activation")
        self.set("activation", name, v.span)
        if call is None:
            return
        if name == "none" and (call.args or call.kwargs):
            raise OptionError("E311", "none() takes no values.", "Write activation = none.", call.span)
        if name == "idle":
            short = {"enter": "enter_threshold", "exit": "exit_threshold", "change": "change_threshold"}
            renamed = CallVal(call.name, call.args, {"idle_" + short.get(k, k).removeprefix("idle_"): x for k, x in call.kwargs.items()}, call.span)
            self._kwargs(renamed, ("idle_enter_threshold", "idle_exit_threshold", "idle_change_threshold",
                                   "idle_min_active", "idle_window",
                                   "idle_probability", "idle_action"), "idle")
        if name == "sigmoid":
            kw = {k: x for k, x in call.kwargs.items()}
            if "k" in kw and ("c" in kw or "d" in kw):
                raise OptionError("E311", "sigmoid() takes either k or (c, d), not both.",
                                  "Give the steepness k, or the level d reached at relative value c.", call.span)
            renamed = CallVal(call.name, call.args, {("sigmoid_" + k if k in ("b", "k", "c", "d") else k): x for k, x in kw.items()}, call.span)
            self._kwargs(renamed, ("sigmoid_b", "sigmoid_k", "sigmoid_c", "sigmoid_d", "rel_window", "sensitivity"), "sigmoid")
            if "k" in kw:
                self.set("sigmoid_c", None, call.span)
                self.set("sigmoid_d", None, call.span)
            elif "c" in kw or "d" in kw:
                self.set("sigmoid_k", None, call.span)

    def _actions(self, v: Value) -> None:
        if isinstance(v, ListVal):
            levels = tuple(coerce(Opt("actions", "level", lo=0, hi=1), x) for x in v.items)
            if not levels:
                raise OptionError("E307", "'actions' is an empty list.", "List at least one action level.", v.span)
            self.set("actions", levels, v.span)
            return
        if isinstance(v, RangeVal):
            self.set("actions", None, v.span)
            self.set("action_range", coerce(SPECS["action_range"], v), v.span)
            return
        if isinstance(v, CallVal) and v.name == "range":
            if len(v.args) != 2:
                raise OptionError("E311", "range() needs a low and a high value.", "Write actions = range(0, 1, count = 100).", v.span)
            lo, hi = v.args
            self.set("actions", None, v.span)
            self.set("action_range", coerce(SPECS["action_range"], RangeVal(lo, hi, v.span)), v.span)
            for k, x in v.kwargs.items():
                if k != "count":
                    raise OptionError("E209", f"range() has no option '{k}'.", "Its only option is count." + did_you_mean(k, ["count"]), x.span)
                self.set("n_candidates", coerce(Opt("count", "int", lo=1), x), x.span)
            return
        raise OptionError("E311", "'actions' must be a list of levels or range(lo, hi, count = n).",
                          "Write actions = [0, 0.5, 1] or actions = range(0, 1, count = 100).", v.span)

    def cross_check(self) -> list[OptionError]:
        """Constraints between parameters (eq. 3.1, 3.6)."""
        v, problems = self.values, []

        def need(cond: bool, key: str, message: str, hint: str) -> None:
            if not cond:
                problems.append(OptionError("E307", message, hint, self.spans.get(key)))

        need(v["eps_min"] <= v["eps_max"], "eps_min", f"eps_min ({v['eps_min']:g}) is above eps_max ({v['eps_max']:g}).",
             "Make eps_min at most eps_max (eq. 3.1).")
        need(v["q_min"] < v["q_max"], "q_min", f"q_min ({v['q_min']:g}) must be below q_max ({v['q_max']:g}).",
             "Make q_min smaller than q_max (eq. 3.1).")
        need(v["idle_enter_threshold"] <= v["idle_exit_threshold"], "idle_enter_threshold",
             "The idle enter threshold is above the exit threshold.", "Make idle enter at most idle exit.")
        if v["sigmoid_d"] is not None:
            need(v["sigmoid_d"] > v["sigmoid_b"], "sigmoid_d", f"sigmoid d ({v['sigmoid_d']:g}) must be above b ({v['sigmoid_b']:g}).",
                 "The cap d at relative value c must exceed the cap b at zero (eq. 3.6).")
        if v["sigmoid_k"] is None:
            need(v["sigmoid_c"] is not None and v["sigmoid_d"] is not None, "sigmoid_c",
                 "The sigmoid needs either k or both c and d.", "Give sigmoid(b = .., c = .., d = ..) or sigmoid(b = .., k = ..).")
        return problems
