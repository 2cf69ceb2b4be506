"""The CBLA parameters: one declarative table, read by the engine, the compiler, the docs and the messages.

Every parameter of thesis chapter 3 (and sculptor's own two) is one row of
:data:`PARAMETERS`: its type, bounds with open or closed ends, unit, thesis
symbol and equation, meaning, default for each node kind (the test bed's
values, original-system-facts.md), the language's aliases, and why its
bounds are where they are. The rules between parameters are :data:`RULES`;
the language's structured values (``model = lasso(0.02)``,
``exploration = adaptive(...)``) are :data:`FORMS`. The engine validates
with :func:`validate_params`, the compiler (sculptor/lang/cbla_params.py)
with :func:`Param.problem` and :func:`rule_problems`, and docs/cbla.md and
docs/language.md carry tables made from these rows (sculptor/doctables.py).

A value is accepted exactly when the engine can run it: bounds were decided
by what the engine does at each end (tests/cbla/test_param_table.py runs
every end), and where the thesis advises more (``zoom_candidates`` > 3) the
advice is in the meaning, not in the bound. No numpy here: the compiler
reads this without importing the engine.
"""

from __future__ import annotations

import difflib
import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sculptor.bounds import in_words, within

#: The node kinds with defaults of their own (the test bed's three and a generic one).
KINDS = ("light", "half_fin", "reflex", "generic")


@dataclass(frozen=True)
class PerKind:
    """A default that differs by node kind."""

    light: Any
    half_fin: Any
    reflex: Any
    generic: Any


#: What a value of each parameter type is, in words (messages and docs).
_TYPE_WORDS = {
    "int": "an integer", "number": "a number", "fraction": "a number",
    "choice": "one of", "model": "'linear', 'lasso' or a scikit-learn regressor class name",
    "range": "a pair (lo, hi) of numbers with lo < hi and a finite hi - lo",
    "actions": "a non-empty list of actions (numbers, or one list of numbers per action) with a finite spread",
    "action": "an action (a number, or one number per action component)",
}


@dataclass(frozen=True)
class Param:
    """One CBLA parameter.

    Attributes
    ----------
    type : str
        ``int``, ``number``, ``fraction`` (a number the language also takes as
        a percentage), ``choice``, ``model``, ``range`` (lo, hi), ``actions``
        (a discrete list of actions) or ``action`` (one action).
    default : Any or PerKind
        The default of every node kind, or of each.
    lo, hi, lo_open, hi_open : float or None, bool
        The bounds (None: unbounded) and whether each end is excluded.
    optional : bool
        None is a value too (``optional_means`` says what it means).
    symbol, equation : str
        The thesis' symbol and the equation (or figure) the parameter appears in.
    aliases : tuple of str
        Other names the language accepts for it (the thesis' symbols).
    why : str
        Why the bounds are where they are, when that is not plain (the decision, for messages and docs).
    """

    name: str
    type: str
    default: Any
    section: str
    meaning: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] = ()
    optional: bool = False
    optional_means: str = ""
    unit: str = ""
    symbol: str = ""
    equation: str = ""
    aliases: tuple[str, ...] = ()
    why: str = ""

    def default_for(self, kind: str) -> Any:
        """The default for node kind ``kind``."""
        return getattr(self.default, kind) if isinstance(self.default, PerKind) else self.default

    def interval(self) -> str:
        """The allowed interval in words ("at least 1", "greater than 0 and below 1"); "" when unbounded."""
        return in_words(self.lo, self.hi, self.lo_open, self.hi_open)

    def expected(self) -> str:
        """What a valid value is, in words: "an integer at least 1", "'adaptive' or 'fixed'"."""
        if self.type == "choice":
            text = " or ".join(repr(c) for c in self.choices)
        elif self.type in ("int", "number", "fraction"):
            text = f"{_TYPE_WORDS[self.type]} {self.interval()}" if self.interval() else "a finite number"
        else:
            text = _TYPE_WORDS[self.type]
        return f"{text}, or None ({self.optional_means})" if self.optional else text

    def in_bounds(self, x: float) -> bool:
        """Whether the finite number ``x`` lies within the bounds."""
        return within(x, self.lo, self.hi, self.lo_open, self.hi_open)

    def problem(self, value: Any) -> str | None:
        """None when ``value`` is valid, else what is expected instead (:meth:`expected`)."""
        if value is None and self.optional:
            return None
        if self.type == "choice":
            ok = value in self.choices
        elif self.type == "model":
            if isinstance(value, str) and (value in self.choices or value in regressors()):
                return None
            close = difflib.get_close_matches(value, regressors(), n=1) if isinstance(value, str) else []
            return self.expected() + (f"; did you mean '{close[0]}'?" if close else "")
        elif self.type == "range":
            ok = (_is_sequence(value) and len(value) == 2 and all(map(_is_number, value)) and value[0] < value[1]
                  and math.isfinite(value[1] - value[0]))
        elif self.type == "actions":
            ok = (_is_sequence(value) and len(value) > 0 and all(map(_is_action, value))
                  and math.isfinite(max(_numbers(value)) - min(_numbers(value))))
        elif self.type == "action":
            ok = _is_action(value)
        else:
            ok = (_is_int(value) if self.type == "int" else _is_number(value)) and self.in_bounds(value)
        return None if ok else self.expected()


@dataclass(frozen=True)
class Form:
    """A structured value of the language, ``parameter = name(...)``: sets the choice ``parameter`` to
    ``name`` and, from the values given, the parameters its options name.

    ``options`` are (short name, parameter) pairs; the first ``positional``
    of them (all when None) may be given in order.
    """

    parameter: str
    name: str
    options: tuple[tuple[str, str], ...] = ()
    positional: int | None = None


@dataclass(frozen=True)
class Rule:
    """A rule between parameters, named after the parameter it is reported at.

    ``holds(p)`` over a complete parameter mapping; ``message(p)`` says what
    is wrong and ``hint(p)`` how to fix it; ``dims`` rules also take the
    node's numbers of sensors and actions, ``(p, n_sensors, n_actions)``.
    """

    name: str
    holds: Callable[..., bool]
    message: Callable[..., str]
    hint: Callable[..., str]
    dims: bool = False


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_sequence(value: Any) -> bool:
    return isinstance(value, Sequence) and not isinstance(value, str)


def _is_action(value: Any) -> bool:
    return _is_number(value) or (_is_sequence(value) and len(value) > 0 and all(map(_is_number, value)))


def _width(action: Any) -> int:
    return 1 if _is_number(action) else len(action)


def _numbers(actions: Any) -> list[float]:
    """Every number of an action or a list of actions."""
    if _is_number(actions):
        return [actions]
    return [x for a in actions for x in _numbers(a)]


def action_bounds(p: Mapping[str, Any]) -> tuple[float, float]:
    """The lowest and highest action: of the discrete ``actions`` when given, else ``action_range``."""
    if p["actions"] is not None:
        numbers = _numbers(p["actions"])
        return min(numbers), max(numbers)
    lo, hi = p["action_range"]
    return lo, hi


@functools.cache
def regressors() -> dict[str, type]:
    """scikit-learn's regressor classes by name (imported only when a model names one)."""
    from sklearn.utils import all_estimators

    return dict(all_estimators(type_filter="regressor"))


#: Every CBLA parameter, by section (thesis chapter 3 in its order, then sculptor's long-run additions).
PARAMETERS: tuple[Param, ...] = (
    # -- prediction model (thesis 3.1.3)
    Param("model", "model", PerKind("lasso", "lasso", "lasso", "linear"), "model",
          "each region's expert: ordinary least squares (`linear`), Lasso, or (the engine, not the language) "
          "any scikit-learn regressor class name, refitted from scratch every tick", equation="3.2",
          choices=("linear", "lasso")),
    Param("lasso_alpha", "number", 0.02, "model",
          "the Lasso penalty, in scikit-learn's scaling: the squared residuals over 2n plus alpha times the "
          "L1 norm of the coefficients", lo=0,
          why="0 is least squares by coordinate descent, which the engine runs"),
    Param("max_exemplars", "int", 500, "model", "exemplars kept per region; the oldest is dropped", lo=4,
          unit="exemplars", why="a region's model needs two more exemplars than sensorimotor dimensions: 4 with "
                                "one sensor and one action, more for a node with more sensors"),
    # -- region splitting (thesis 3.1.5)
    Param("split_threshold", "int", PerKind(70, 16, 100, 40), "split",
          "criterion 1: a region may split when it holds more than tau1 exemplars", lo=1, unit="exemplars",
          symbol="tau1", equation="3.3", aliases=("tau1",)),
    Param("split_threshold_growth", "number", PerKind(1.2, 1.2, 1.2, 1.0), "split",
          "the children of a split get the parent's tau1 times this", lo=1,
          why="below 1 the thresholds would shrink with every split"),
    Param("mean_error_threshold", "number", PerKind(0.02, 0.02, 0.04, 0.0), "split",
          "criterion 2: a region may split only while its mean error exceeds tau2", lo=0,
          unit="normalised sensor units (0..1)", symbol="tau2", equation="3.4", aliases=("tau2",)),
    Param("split_quality", "number", PerKind(0.3, 0.3, 0.3, 0.0), "split",
          "a split is kept only if its quality, 1 - relative variance, reaches this", lo=0, equation="3.5",
          why="above 1 no split is ever kept, which the engine runs"),
    Param("split_quality_decay", "number", PerKind(0.9, 0.9, 0.9, 1.0), "split",
          "the children's quality threshold is the quality their split reached times the decay of their "
          "parent's level; the root's level has this decay", lo=0, hi=1,
          why="0 lets children split at any quality, which the engine runs"),
    Param("quality_decay_rule", "choice", "compounding", "split",
          "how the decay changes from level to level: `compounding`, the 2016 original's (each level's decay "
          "is the parent level's d times (2 - d): 0.9, 0.99, 0.9999, ..., cbla_expert.py:212), or `constant` "
          "(sculptor's former rule: every level decays by split_quality_decay)",
          choices=("compounding", "constant")),
    Param("split_lock_count", "int", PerKind(20, 3, 20, 1), "split",
          "after a retracted split, appends before splitting is tried again", lo=0, unit="appends"),
    Param("zoom_candidates", "int", 5, "split",
          "k of the divide-and-zoom-in cut search: candidates probed between the ends per zoom round; the "
          "thesis advises k > 3", lo=2, symbol="k", equation="Figure 3.6",
          why="with k = 1 the best probe's neighbours are the range's own ends, so a zoom never narrows it"),
    Param("zoom_rounds", "int", 4, "split", "zoom rounds at most before the final step evaluates every candidate "
                                           "left", lo=1),
    Param("cut_search", "choice", "divide_and_zoom", "split",
          "how a split's cut is found: `divide_and_zoom`, the thesis' search for the lowest relative variance "
          "(eq. 3.5, Figure 3.6; the 2016 original), or `random`, the Feb-2015 engine's (Oudeyer's): 50 cut "
          "values per SM dimension drawn at random from 100 points over the exemplars' span, the lowest sum "
          "over both sides of size x label variance / mean square label wins (RegionSplitter.py:116-176 at "
          "f0feabc of the original)", choices=("divide_and_zoom", "random"), equation="3.5"),
    # -- knowledge gain assessor (thesis Figure 3.3)
    Param("kga_window", "int", PerKind(2, 1, 2, 10), "kga", "errors averaged into the mean error <e(t+1)>", lo=1,
          unit="errors", symbol="delta", equation="Figure 3.3", aliases=("delta",)),
    Param("kga_offset", "int", PerKind(4, 2, 5, 30), "kga",
          "how far back metaM's window <e(t+1-tau)> lies; reward = <e(t+1-tau)> - <e(t+1)>", lo=0,
          unit="errors", symbol="tau", equation="Figure 3.3", aliases=("tau",)),
    Param("initial_error", "number", 1.0, "kga",
          "the error a root region's history starts filled with (children copy their parent's errors): 1.0 in "
          "the 2016 original (cbla_expert.py:29), 0.0 in the 2015 engine (RegionsManager.py:37)", lo=0,
          unit="normalised sensor units (0..1)"),
    Param("reward_rounding", "number", None, "kga",
          "rewards are rounded to the nearest multiple of this before they enter the action value (the 2015 "
          "engine rounded to 0.01 counts, RegionsManager.py:398)", lo=0, lo_open=True, optional=True,
          optional_means="not rounded", unit="normalised sensor units (0..1)",
          why="a step of 0 has no multiples to round to"),
    Param("action_value", "choice", "mean", "kga",
          "the rule that turns rewards into a region's action value q (Algorithm 1, line 10): `mean`, the mean "
          "of the last reward_smoothing rewards (the 2016 original, cbla_expert.py:275-279), or `cumulative`, "
          "q += value_rate x reward per exemplar (the 2015 engine of the thesis' 5.1 run, "
          "RegionsManager.py:217-218)", choices=("mean", "cumulative"), equation="Algorithm 1"),
    Param("reward_smoothing", "int", PerKind(3, 1, 10, 1), "kga",
          "rewards averaged into the action value q by the `mean` rule", lo=1, unit="rewards"),
    Param("value_rate", "number", 0.25, "kga",
          "the rate of the `cumulative` rule, q += value_rate x reward (0.25 in the 2015 engine)", lo=0,
          why="a negative rate would value most the regions whose error grows"),
    Param("child_value", "choice", "zero", "split",
          "the action value a split's children start with: `zero`, as both originals (2015 "
          "RegionsManager.py:41, 2016 cbla_expert.py:30, 65: children copy errors, rewards and counts, not "
          "the value), or `inherit` the parent's (sculptor's former rule)", choices=("zero", "inherit"),
          equation="Figure 3.4"),
    # -- exploration (thesis eq. 3.1)
    Param("exploration", "choice", "adaptive", "exploration",
          "epsilon-greedy action selection, `adaptive` or `fixed`; the original ran a fixed 0.3, its adaptive "
          "code being dead (a defect the facts file lists)", choices=("adaptive", "fixed"),
          equation="3.1"),
    Param("epsilon", "fraction", 0.3, "exploration", "the exploration probability when `fixed`", lo=0, hi=1,
          symbol="epsilon"),
    Param("eps_min", "fraction", 0.01, "exploration", "adaptive epsilon at action values q >= q_max", lo=0, hi=1,
          symbol="eps_min", equation="3.1a"),
    Param("eps_max", "fraction", 0.4, "exploration", "adaptive epsilon at action values q <= q_min", lo=0, hi=1,
          symbol="eps_max", equation="3.1a"),
    Param("q_min", "number", -0.03, "exploration", "the action value at and below which epsilon is eps_max",
          symbol="q_min", equation="3.1b"),
    Param("q_max", "number", 0.004, "exploration", "the action value at and above which epsilon is eps_min",
          symbol="q_max", equation="3.1c"),
    # -- candidate actions (Algorithm 1, line 4)
    Param("actions", "actions", None, "actions", "the candidate actions M'(t), a discrete list", optional=True,
          optional_means="sample action_range", symbol="M'(t)", equation="Algorithm 1"),
    Param("action_range", "range", (0.0, 1.0), "actions",
          "the range candidates are sampled from; the node's output maps it onto 0..1"),
    Param("n_candidates", "int", 100, "actions", "candidates sampled from the range each tick", lo=1,
          unit="candidates"),
    # -- activation (thesis 3.1.5 "Action Selection", eq. 3.6-3.9)
    Param("activation", "choice", PerKind("sigmoid", "sigmoid", "sigmoid", "none"), "activation",
          "how the knowledge-gain potential limits the output: `none`, `idle` (threshold Idle Mode) or "
          "`sigmoid` (an output cap, eq. 3.6)", choices=("none", "idle", "sigmoid")),
    Param("idle_enter_threshold", "number", 1.5, "idle",
          "enter idle when the potential (the relative action value over idle_window) falls below this", lo=0),
    Param("idle_exit_threshold", "number", PerKind(20.0, 30.0, 25.0, 20.0), "idle",
          "leave idle when the potential exceeds this", lo=0),
    Param("idle_change_threshold", "number", PerKind(20.0, 30.0, 25.0, 20.0), "idle",
          "leave idle when the potential's change since the last tick exceeds this; below the exit threshold "
          "a sudden rise wakes the node (the potential is never negative, so at the exit threshold a change "
          "alone cannot)", lo=0),
    Param("idle_min_active", "int", PerKind(20, 5, 30, 20), "idle", "active ticks before idling is allowed again",
          lo=0, unit="ticks"),
    Param("idle_window", "int", PerKind(60, 15, 100, 60), "idle",
          "W of the relative action value that drives idle mode", lo=1, unit="ticks"),
    Param("idle_probability", "fraction", 0.9, "idle", "while idle, the idle action is taken with this "
                                                       "probability", lo=0, hi=1),
    Param("idle_action", "action", None, "idle", "the action taken while idle", optional=True,
          optional_means="the least-power action"),
    Param("sigmoid_b", "number", PerKind(0.01, 0.05, 0.005, 1e-5), "sigmoid",
          "the output cap at zero potential", lo=0, hi=1, lo_open=True, hi_open=True, symbol="b",
          equation="3.6b", why="a = ln(1/b - 1) is finite only for 0 < b < 1"),
    Param("sigmoid_k", "number", None, "sigmoid", "the sigmoid's steepness", lo=0, lo_open=True, optional=True,
          optional_means="derived from sigmoid_c and sigmoid_d", symbol="k", equation="3.6a"),
    Param("sigmoid_c", "number", PerKind(15.0, 7.5, 10.0, 20.0), "sigmoid",
          "the potential at which the cap reaches sigmoid_d (fixes k = (a - ln(1/d - 1)) / c)", lo=0,
          lo_open=True, optional=True, optional_means="sigmoid_k is given", equation="3.6a"),
    Param("sigmoid_d", "number", PerKind(0.9, 0.9, 0.99, 0.9), "sigmoid", "the cap reached at potential sigmoid_c",
          lo=0, hi=1, lo_open=True, hi_open=True, optional=True, optional_means="sigmoid_k is given",
          equation="3.6a", why="ln(1/d - 1) is finite only for 0 < d < 1, and d must be above sigmoid_b"),
    Param("rel_window", "int", PerKind(75, 10, 150, 15), "sigmoid",
          "the window W of the mean squared action value", lo=1, unit="ticks", symbol="W", equation="3.7-3.8",
          aliases=("W",)),
    Param("sensitivity", "number", 0.00015, "sigmoid",
          "the floor of the mean squared action value in the relative action value's denominator (the thesis' "
          "low and high sensitivity runs used 0.00025 and 0.00015)", lo=0, lo_open=True, symbol="nu",
          equation="3.9", aliases=("nu",), why="the relative value divides by it before any value was seen"),
    Param("cap_value", "choice", "best", "sigmoid",
          "the action value that drives the output cap through eq. 3.7-3.9: `best`, the best candidate's, as "
          "the 2016 original (cbla_learner.py:73, the cap then limits the next tick's candidates), or "
          "`learnt`, the value the learning region's KGA just produced (sculptor's former rule)",
          choices=("best", "learnt"), equation="3.6-3.9"),
    # -- sculptor's additions for long runs (thesis 6.1)
    Param("merge_tolerance", "number", 0.01, "long runs",
          "sibling regions whose models agree within this are merged back (sculptor's own: neither original "
          "merges; 0 never merges)", lo=0),
    Param("max_regions", "int", 32, "long runs", "the most leaf regions a node keeps, so months of running keep "
                                                 "bounded memory", lo=1, unit="regions"),
)

#: The rows of :data:`PARAMETERS` by name.
BY_NAME: dict[str, Param] = {p.name: p for p in PARAMETERS}
#: Other names the language accepts -> the parameter's name.
ALIASES: dict[str, str] = {alias: p.name for p in PARAMETERS for alias in p.aliases}

#: The language's structured values (``parameter = name(...)``).
FORMS: tuple[Form, ...] = (
    Form("model", "linear"),
    Form("model", "lasso", (("alpha", "lasso_alpha"),)),
    Form("action_value", "mean", (("rewards", "reward_smoothing"),)),
    Form("action_value", "cumulative", (("rate", "value_rate"),)),
    Form("exploration", "fixed", (("epsilon", "epsilon"),)),
    Form("exploration", "adaptive", (("eps_min", "eps_min"), ("eps_max", "eps_max"), ("q_min", "q_min"),
                                     ("q_max", "q_max"))),
    Form("activation", "none"),
    Form("activation", "idle", (("enter", "idle_enter_threshold"), ("exit", "idle_exit_threshold"),
                                ("change", "idle_change_threshold"), ("min_active", "idle_min_active"),
                                ("window", "idle_window"), ("probability", "idle_probability"),
                                ("action", "idle_action"))),
    Form("activation", "sigmoid", (("b", "sigmoid_b"), ("c", "sigmoid_c"), ("d", "sigmoid_d"), ("k", "sigmoid_k"),
                                   ("W", "rel_window"), ("nu", "sensitivity")), positional=3),
)

#: Parameters that are alternative ways to give one thing: setting one group clears the others (to None).
ALTERNATIVES: tuple[tuple[tuple[str, ...], ...], ...] = ((("sigmoid_k",), ("sigmoid_c", "sigmoid_d")),)

def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' if n != 1 else ''}"


#: The rules between parameters.
RULES: tuple[Rule, ...] = (
    Rule("eps_min", lambda p: p["eps_min"] <= p["eps_max"],
         lambda p: f"eps_min ({p['eps_min']:g}) is above eps_max ({p['eps_max']:g})",
         lambda p: "Make eps_min at most eps_max (eq. 3.1a)."),
    Rule("q_min", lambda p: p["q_min"] < p["q_max"],
         lambda p: f"q_min ({p['q_min']:g}) must be below q_max ({p['q_max']:g})",
         lambda p: "Make q_min smaller than q_max: eq. 3.1b divides by q_min - q_max."),
    Rule("idle_enter_threshold", lambda p: p["idle_enter_threshold"] <= p["idle_exit_threshold"],
         lambda p: f"The idle enter threshold ({p['idle_enter_threshold']:g}) is above the exit threshold "
                   f"({p['idle_exit_threshold']:g})",
         lambda p: "Make idle enter at most idle exit: above it, a potential between the two would enter idle "
                   "and leave it again on the next tick."),
    Rule("sigmoid_c", lambda p: p["sigmoid_k"] is not None or None not in (p["sigmoid_c"], p["sigmoid_d"]),
         lambda p: "The sigmoid needs either k or both c and d",
         lambda p: "Give sigmoid(b = .., c = .., d = ..) or sigmoid(b = .., k = ..) (eq. 3.6a)."),
    Rule("sigmoid_d", lambda p: p["sigmoid_k"] is not None or p["sigmoid_d"] is None or p["sigmoid_d"] > p["sigmoid_b"],
         lambda p: f"sigmoid d ({p['sigmoid_d']:g}) must be above b ({p['sigmoid_b']:g})",
         lambda p: "The cap d at relative value c must exceed the cap b at zero, so that k > 0 (eq. 3.6)."),
    Rule("idle_action", lambda p: p["idle_action"] is None
         or all(action_bounds(p)[0] <= x <= action_bounds(p)[1] for x in _numbers(p["idle_action"])),
         lambda p: f"The idle action ({p['idle_action']}) lies outside the actions, {action_bounds(p)[0]:g} to "
                   f"{action_bounds(p)[1]:g}",
         lambda p: "Choose an idle action within the action range (or the actions' span)."),
    Rule("max_exemplars", lambda p, ns, na: p["max_exemplars"] >= ns + na + 2,
         lambda p, ns, na: f"max_exemplars ({p['max_exemplars']}) is too small for "
                           f"{_plural(ns, 'sensor')} and {_plural(na, 'action')}",
         lambda p, ns, na: f"Make max_exemplars at least {ns + na + 2}, two more than the sensorimotor dimensions.",
         dims=True),
    Rule("actions", lambda p, ns, na: p["actions"] is None or all(_width(a) == na for a in p["actions"]),
         lambda p, ns, na: f"Each action must have {_plural(na, 'component')}",
         lambda p, ns, na: "Give each action as one number per actuator.", dims=True),
    Rule("idle_action", lambda p, ns, na: p["idle_action"] is None or _width(p["idle_action"]) == na,
         lambda p, ns, na: f"The idle action must have {_plural(na, 'component')}",
         lambda p, ns, na: "Give the idle action one number per actuator, or leave it out (the least-power action).",
         dims=True),
)


def defaults(kind: str = "generic") -> dict[str, Any]:
    """Every parameter with its default for node kind ``kind``."""
    return {p.name: p.default_for(kind) for p in PARAMETERS}


#: Defaults of the "generic" column of the original system's table.
DEFAULTS: dict[str, Any] = defaults("generic")
#: Defaults per node kind of the test bed (facts file).
DEFAULTS_BY_KIND: dict[str, dict[str, Any]] = {kind: defaults(kind) for kind in KINDS}


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a parameter set: the parameter it is reported at, what, and the fix."""

    name: str
    message: str
    hint: str


def rule_problems(p: Mapping[str, Any], n_sensors: int | None = None, n_actions: int | None = None) -> list[Problem]:
    """Every rule that ``p`` (complete, each value valid on its own) breaks; the rules that need
    the node's dimensions only when both are given."""
    out = []
    for rule in RULES:
        if rule.dims and (n_sensors is None or n_actions is None):
            continue
        args = (p, n_sensors, n_actions) if rule.dims else (p,)
        if not rule.holds(*args):
            out.append(Problem(rule.name, rule.message(*args), rule.hint(*args)))
    return out


class ParameterError(ValueError):
    """A bad engine parameter; the message names it and says what is allowed."""


def _fail(name: str, value: Any, expected: str) -> None:
    raise ParameterError(f"CBLA parameter '{name}' = {value!r}: expected {expected}")


def check_value(name: str, value: Any) -> None:
    """Raise :class:`ParameterError` unless ``value`` is valid for parameter ``name`` on its own."""
    param = BY_NAME[name]
    expected = param.problem(value)
    if expected is not None:
        _fail(name, value, expected + (f" ({param.why})" if param.why else ""))


def validate_params(params: Mapping[str, Any], n_sensors: int, n_actions: int) -> None:
    """Check engine parameters against the table; raise :class:`ParameterError` naming the first bad one.

    Missing names take :data:`DEFAULTS`; unknown names are refused with the
    closest known name as a hint.
    """
    if not _is_int(n_sensors) or n_sensors < 1:
        _fail("n_sensors", n_sensors, "an integer at least 1")
    if not _is_int(n_actions) or n_actions < 1:
        _fail("n_actions", n_actions, "an integer at least 1")
    for name in params:
        if name not in BY_NAME:
            close = difflib.get_close_matches(name, BY_NAME, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ParameterError(f"unknown CBLA parameter '{name}'{hint}")
    p = {**DEFAULTS, **params}
    for param in PARAMETERS:
        check_value(param.name, p[param.name])
    for problem in rule_problems(p, n_sensors, n_actions):
        raise ParameterError(f"CBLA parameter '{problem.name}': {problem.message}. {problem.hint}")


def logit_complement(y: float) -> float:
    """ln(1/y - 1) for 0 < y < 1, as ln(1 - y) - ln(y): finite for every such y (1/y overflows below 5.6e-309)."""
    return math.log1p(-y) - math.log(y)


def sigmoid_k(p: Mapping[str, Any]) -> float:
    """Steepness k of eq. 3.6a, given directly or derived so the cap is d at relative value c:
    k = (a - ln(1/d - 1)) / c with a = ln(1/b - 1) (eq. 3.6b)."""
    if p["sigmoid_k"] is not None:
        return float(p["sigmoid_k"])
    return (logit_complement(p["sigmoid_b"]) - logit_complement(p["sigmoid_d"])) / p["sigmoid_c"]
