"""Prescribed behaviour: `when`/`until`/`unless` rules, `otherwise` and
`random(...)` turned into the rule dataclasses of sculptor.graph.

Thresholds stay in raw device units (12-bit counts for IR and light); a
node's output read as a virtual input is 0..1, so `%` is allowed there.
"""

from __future__ import annotations

from typing import Callable

from sculptor import units
from sculptor.graph import Action, Compare, Prescribed, RandomActivation, Rule, Trigger
from sculptor.lang.diagnostics import did_you_mean
from sculptor.lang.model import RAction, RCond, RRandom, RSection
from sculptor.lang.options import Opt, OptionError, coerce
from sculptor.lang.values import Quantity, RefVal, Text

BindInput = Callable[[RefVal], str | None]
BindNode = Callable[[RefVal], str | None]

_LEVEL = Opt("level", "level", lo=0, hi=1)
_TIME = {w: Opt(w, "time", lo=0, lo_open=True) for w in ("hold", "on", "off", "every")}
_RATE = Opt("rate", "number", lo=0, lo_open=True)
_RANDOM_OPTS = ("every", "probability", "neighbours", "neighbour_probability")
_PROBABILITY = {w: Opt(w, "level", lo=0, hi=1) for w in ("probability", "neighbour_probability")}
_NEIGHBOURS = Opt("neighbours", "refs")


#: the clause words each kind of action takes
_ALLOWED = {"set": {"set", "hold"}, "off_alone": {"off_alone", "hold"}, "ramp": {"ramp", "rate", "hold"},
            "pulse": {"pulse", "on", "off", "hold"}, "hold": {"hold"}}


def action(a: RAction) -> Action:
    """One action block: set / off / ramp ... rate / pulse ... on ... off / hold."""
    words: dict[str, object] = {}
    for c in a.clauses:
        key = "off_alone" if c.word == "off" and c.value is None else c.word
        if key in words:
            raise OptionError("E206", f"'{c.word}' appears twice in one action.", "Keep one.", c.span)
        words[key] = c
    kinds = [k for k in ("set", "off_alone", "ramp", "pulse") if k in words]
    if len(kinds) > 1:
        raise OptionError("E311", "An action does one thing: set, off, ramp or pulse.", "Keep one of them.", a.span)

    def value(word: str, opt: Opt):
        c = words.get(word)
        if c is None:
            return None
        if c.value is None:
            raise OptionError("E104", f"'{word}' needs a value.", f"Write e.g. '{word} {'1 s' if opt.type == 'time' else '100 %'}'.", c.span)
        return coerce(opt, c.value)

    hold = value("hold", _TIME["hold"])
    kind = kinds[0] if kinds else "hold"
    if kind == "hold" and hold is None:
        raise OptionError("E104", "The action block is empty.", "Write e.g. '{ set 100 % }' or '{ off }'.", a.span)
    allowed = _ALLOWED[kind]
    for w, c in words.items():
        if w not in allowed:
            raise OptionError("E311", f"'{c.word}' does not go with '{kind.replace('_alone', '')}'.",
                              "rate goes with ramp; on and off times go with pulse.", c.span)
    if kind == "pulse":
        on, off = value("on", _TIME["on"]), value("off", _TIME["off"])
        if on is None or off is None:
            raise OptionError("E310", "A pulse needs its on and off times.", "Write e.g. '{ pulse 100 %, on 1 s, off 1 s }'.", a.span)
        return Action("pulse", value("pulse", _LEVEL), on_time=on, off_time=off, hold=hold)
    if kind == "ramp":
        rate = value("rate", _RATE)
        if rate is None:
            raise OptionError("E310", "A ramp needs a rate (level change per second).", "Write e.g. '{ ramp 100 %, rate 0.2 }'.", a.span)
        return Action("ramp", value("ramp", _LEVEL), rate=rate, hold=hold)
    if kind == "set":
        return Action("set", value("set", _LEVEL), hold=hold)
    if kind == "off_alone":
        return Action("set", 0.0, hold=hold)
    return Action("hold", 0.0, hold=hold)


def _compares(conds: tuple[RCond, ...], bind: BindInput) -> tuple[Compare, ...] | None:
    out, ok = [], True
    for c in conds:
        name = bind(c.ref)
        if name is None:
            ok = False
            continue
        v = c.value
        unit = units.lookup(v.unit) if isinstance(v, Quantity) else None
        if not isinstance(v, Quantity) or (v.unit is not None and (unit is None or unit.dimension != "fraction")):
            raise OptionError("E311", "A condition compares with a plain number (raw sensor units).",
                              "Write e.g. 'ir_f > 1000'.", v.span)
        out.append(Compare(name, c.op, v.value * unit.factor if unit is not None else v.value))
    return tuple(out) if ok else None


def _random(r: RRandom, bind_node: BindNode, act: Callable[[RAction], Action]) -> RandomActivation:
    call = r.call
    if call.args:
        raise OptionError("E311", "random() in a prescribed block takes named options.",
                          "Write random(every = 1 s, probability = 10 %) { ... }.", call.span)
    for k, v in call.kwargs.items():
        if k not in _RANDOM_OPTS:
            raise OptionError("E209", f"random() has no option '{k}'.",
                              f"Its options are: {', '.join(_RANDOM_OPTS)}." + did_you_mean(k, _RANDOM_OPTS), v.span)
    if r.action is None:
        raise OptionError("E310", "random() needs an action block.", "Write random(every = 1 s) { set 100 %, hold 3 s }.", call.span)
    kw = call.kwargs
    every = coerce(_TIME["every"], kw["every"]) if "every" in kw else 1.0
    p = kw.get("probability")
    if p is None or (isinstance(p, RefVal) and p.parts == ("cluster",)) or (isinstance(p, Text) and p.value == "cluster"):
        probability = None
    else:
        probability = coerce(_PROBABILITY["probability"], p)
    neighbours = []
    nb = kw.get("neighbours")
    for ref in (coerce(_NEIGHBOURS, nb) if nb is not None else ()):
        name = bind_node(ref)
        if name is not None:
            neighbours.append(f"node:{name}")
    np_ = (coerce(_PROBABILITY["neighbour_probability"], kw["neighbour_probability"])
           if "neighbour_probability" in kw else 0.05)
    return RandomActivation(every, probability, act(r.action), tuple(neighbours), np_)


class Actions:
    """:func:`action` of each action block, once per block: the resolver shares one
    block of constants among all instances of a template."""

    def __init__(self) -> None:
        self.done: dict[int, tuple[RAction, Action]] = {}

    def __call__(self, a: RAction) -> Action:
        hit = self.done.get(id(a))
        if hit is not None and hit[0] is a:
            return hit[1]
        out = action(a)
        self.done[id(a)] = (a, out)
        return out


def prescribed(sec: RSection, bind: BindInput, bind_node: BindNode, errors: list[OptionError],
               act: Callable[[RAction], Action] = action) -> Prescribed | None:
    """The node's Prescribed rules; problems are appended to `errors` (None when any).
    `act` converts an action block (:class:`Actions` to convert each block once)."""
    before = len(errors)
    for key, p in sec.props.items():
        errors.append(OptionError("E209", f"'{key}' is not an option of a prescribed block.",
                                  "A prescribed block holds 'when' rules, 'otherwise' and 'random(...)'.", p.key_span))
    rules = []
    for r in sec.rules:
        try:
            on, off, unless = _compares(r.when, bind), _compares(r.until, bind), _compares(r.unless, bind)
            rule_action = act(r.action)
            if None not in (on, off, unless):
                rules.append(Rule(Trigger(on, off), rule_action, unless))
        except OptionError as exc:
            errors.append(exc)
    otherwise = Action("set", 0.0)
    if sec.otherwise is not None:
        try:
            otherwise = act(sec.otherwise)
        except OptionError as exc:
            errors.append(exc)
    rnd = None
    for extra in sec.randoms[1:]:
        errors.append(OptionError("E206", "A prescribed block has more than one random(...).", "Keep one.", extra.span))
    if sec.randoms:
        try:
            rnd = _random(sec.randoms[0], bind_node, act)
        except OptionError as exc:
            errors.append(exc)
    if len(errors) > before:
        return None
    return Prescribed(tuple(rules), otherwise, rnd)
