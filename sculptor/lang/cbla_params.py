"""CBLA parameters in the language: values read from a cbla block or profile, checked against the table.

Every fact about a parameter (type, bounds, default per node kind, thesis
symbol, aliases) is in the engine's table, sculptor.cbla.params; this module
only turns the language's values into the engine's: units and percentages
(sculptor.lang.options), the structured forms of the table's ``FORMS``
(``model = lasso(0.02)``, ``exploration = adaptive(...)``,
``activation = sigmoid(b, c, d)``), ``actions = [..] | lo..hi |
range(lo, hi, count = n)``, and the aliases (tau1, tau2, delta, tau, W, nu).
A value is then checked by the same table functions the engine's
validation calls, so the compiler accepts exactly what the engine runs.
"""

from __future__ import annotations

from typing import Any

from sculptor.cbla.params import ALIASES, ALTERNATIVES, BY_NAME, DEFAULTS_BY_KIND, FORMS, PARAMETERS, Form, rule_problems
from sculptor.lang.diagnostics import did_you_mean
from sculptor.lang.model import RProp
from sculptor.lang.options import Opt, OptionError, coerce
from sculptor.lang.values import CallVal, ListVal, RangeVal, RefVal, Value

#: How the language reads a value of each table type (bounds are the table's, checked after).
_READ_AS = {"int": "int", "number": "number", "fraction": "level", "choice": "choice", "range": "range",
            "action": "level"}

#: The option each parameter's value is read as.
SPECS: dict[str, Opt] = {p.name: Opt(p.name, _READ_AS[p.type], choices=p.choices) for p in PARAMETERS
                         if p.type in _READ_AS}
#: How one action of an ``actions`` list is read.
_ACTION = Opt("actions", "level")

#: Parameter -> its structured forms by name.
_FORMS: dict[str, dict[str, Form]] = {}
for _form in FORMS:
    _FORMS.setdefault(_form.parameter, {})[_form.name] = _form

#: The parameters written in a structured way (forms, or the actions' list and range).
STRUCTURED = (*_FORMS, "actions")

#: How the language writes the candidate actions (the docs' tables say it so).
SYNTAX = {"actions": "`[a, b, ..]`, `lo..hi`, `range(lo, hi, count = n)`, `range(lo, hi, step = s)` (the grid lo, lo + s, .., hi)",
          "action_range": "`actions = lo..hi` or `actions = range(lo, hi)`",
          "n_candidates": "`count` in `actions = range(..)`"}

#: every parameter name the language accepts in a cbla block or profile
NAMES = tuple(sorted(set(BY_NAME) | set(ALIASES)))

#: loop period (s) and samples averaged per step, per node kind
TIMING = {"light": (1.0, 15), "half_fin": (5.0, 20), "reflex": (0.5, 5), "generic": (5.0, 30)}


def defaults(kind: str) -> dict[str, Any]:
    """Every CBLA parameter with its default for node kind `kind` (the engine's table)."""
    return dict(DEFAULTS_BY_KIND[kind])


def node_problems(values: dict[str, Any], n_sensors: int) -> list[OptionError]:
    """The table's rules that a node's checked parameters break given its sensor count (one action per
    node: the runtime drives one output), without spans."""
    return [OptionError("E307", p.message, p.hint, None) for p in rule_problems(values, n_sensors, 1)]


class Params:
    """Applies cbla-block and profile settings on top of a kind's defaults."""

    def __init__(self, kind: str):
        self.values = defaults(kind)
        self.spans: dict[str, Any] = {}

    def set(self, key: str, value: Any, span) -> None:
        """Set one parameter; one of a group of alternatives (sigmoid k, or c and d) clears the others."""
        self.values[key] = value
        self.spans[key] = span
        for groups in ALTERNATIVES:
            if any(key in group for group in groups):
                for other in (name for group in groups if key not in group for name in group):
                    self.values[other] = None

    def apply(self, prop: RProp) -> None:
        key = ALIASES.get(prop.key, prop.key)
        if key in _FORMS:
            self._form(key, prop.value)
        elif key == "actions":
            self._actions(prop.value)
        elif key in SPECS:
            self.set(key, self._read(key, prop.value), prop.value.span)
        else:
            raise OptionError("E209", f"'{prop.key}' is not a CBLA parameter.",
                              ("See docs/language.md for the parameter names." + did_you_mean(prop.key, NAMES)), prop.key_span)

    def _read(self, key: str, v: Value) -> Any:
        """The engine's value of parameter ``key`` written as ``v``, refused unless the table allows it."""
        value = coerce(SPECS[key], v)
        param = BY_NAME[key]
        if param.problem(value) is not None:
            allowed = param.interval() or param.expected()
            shown = f" (it is {value:g})" if isinstance(value, (int, float)) else ""
            raise OptionError("E307", f"'{key}' must be {allowed}{shown}.",
                              f"Change '{key}' to a value {allowed}" + (f": {param.why}." if param.why else "."), v.span)
        return value

    def _call(self, v: Value, allowed: tuple[str, ...], what: str) -> tuple[str, CallVal | None]:
        if isinstance(v, RefVal) and len(v.parts) == 1 and v.parts[0] in allowed:
            return v.parts[0], None
        if isinstance(v, CallVal) and v.name in allowed:
            return v.name, v
        word = v.dotted if isinstance(v, RefVal) else v.name if isinstance(v, CallVal) else None
        raise OptionError("E307", f"'{what}' must be one of {', '.join(allowed)}.",
                          f"Write e.g. {what} = {allowed[-1]}(...)." + (did_you_mean(word, allowed) if word else ""), v.span)

    def _form(self, key: str, v: Value) -> None:
        """``key = name`` or ``key = name(values)``: one of the table's forms of ``key``."""
        forms = _FORMS[key]
        name, call = self._call(v, tuple(forms), key)
        self.set(key, name, v.span)
        if call is None:
            return
        form = forms[name]
        if not form.options and (call.args or call.kwargs):
            raise OptionError("E311", f"{name}() takes no values.", f"Write {key} = {name}.", call.span)
        ordered = form.options[:form.positional]
        if len(call.args) > len(ordered):
            raise OptionError("E311", f"{name}() takes at most {len(ordered)} values here.",
                              f"Name them: {', '.join(short for short, _ in form.options)}.", call.span)
        given = {param: value for (_, param), value in zip(ordered, call.args)}
        shorts = [short for short, _ in form.options]
        for word, value in call.kwargs.items():
            param = _option(form, word)
            if param is None:
                raise OptionError("E209", f"{name}() has no option '{word}'.",
                                  f"Its options are: {', '.join(shorts)}." + did_you_mean(word, shorts), value.span)
            given[param] = value
        short = {param: s for s, param in form.options}
        for groups in ALTERNATIVES:
            used = [group for group in groups if any(p in given for p in group)]
            if len(used) > 1:
                words = [" and ".join(short[p] for p in group) for group in groups]
                raise OptionError("E311", f"{name}() takes either {' or '.join(words)}, not both.",
                                  f"Give {' or '.join(words)}.", call.span)
        for param, value in given.items():
            self.set(param, self._read(param, value), value.span)

    def _actions(self, v: Value) -> None:
        if isinstance(v, ListVal):
            self.set("actions", tuple(coerce(_ACTION, x) for x in v.items), v.span)
            if BY_NAME["actions"].problem(self.values["actions"]) is not None:
                raise OptionError("E307", "'actions' is an empty list.", "List at least one action level.", v.span)
            return
        if isinstance(v, CallVal) and v.name == "range":
            if len(v.args) != 2:
                raise OptionError("E311", "range() needs a low and a high value.", "Write actions = range(0, 1, count = 100).", v.span)
            for k, x in v.kwargs.items():
                if k not in ("count", "step"):
                    raise OptionError("E209", f"range() has no option '{k}'.", "Its options are count and step."
                                      + did_you_mean(k, ["count", "step"]), x.span)
            if len(v.kwargs) > 1:
                raise OptionError("E311", "range() takes either count or step, not both.",
                                  "Give count = n to sample n actions each tick, or step = s for the fixed grid lo, lo + s, .., hi.",
                                  v.span)
            if "step" in v.kwargs:
                self._grid(RangeVal(*v.args, v.span), v.kwargs["step"])
                return
            if "count" in v.kwargs:
                self.set("n_candidates", self._read("n_candidates", v.kwargs["count"]), v.kwargs["count"].span)
            v = RangeVal(*v.args, v.span)
        if isinstance(v, RangeVal):
            self.set("actions", None, v.span)
            self.set("action_range", self._read("action_range", v), v.span)
            return
        raise OptionError("E311", "'actions' must be a list of levels or range(lo, hi, count = n).",
                          "Write actions = [0, 0.5, 1] or actions = range(0, 1, count = 100).", v.span)

    def _grid(self, bounds: RangeVal, step: Value) -> None:
        """``actions = range(lo, hi, step = s)``: the discrete actions lo, lo + s, .., hi (hi - lo a whole
        number of steps, as the 2015 engine's 101 duties 0..100 are)."""
        lo, hi = self._read("action_range", bounds)
        s = coerce(Opt("step", "number"), step)
        n = round((hi - lo) / s) if s > 0 else 0
        if n < 1 or abs(n * s - (hi - lo)) > 1e-9 * (hi - lo):
            raise OptionError("E307", f"range() step {s:g} does not divide {lo:g}..{hi:g} into whole steps.",
                              "Choose a step that fits a whole number of times, e.g. step = 0.01 for 0..1.", step.span)
        self.set("actions", tuple(lo + (hi - lo) * i / n for i in range(n + 1)), bounds.span)

    def cross_check(self) -> list[OptionError]:
        """The table's rules between parameters (eq. 3.1, 3.6, idle mode)."""
        return [OptionError("E307", f"{p.message}.", p.hint, self.spans.get(p.name)) for p in rule_problems(self.values)]


def _option(form: Form, word: str) -> str | None:
    """The parameter that ``word`` names in ``form``: a short name, the parameter's own name or an alias."""
    word = ALIASES.get(word, word)
    for short, param in form.options:
        if word in (short, param):
            return param
    return None


__all__ = ["NAMES", "Params", "SPECS", "STRUCTURED", "TIMING", "defaults", "node_problems"]
