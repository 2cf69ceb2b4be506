"""Typed options: turning an evaluated value into the number, time, level,
name or list an option expects, with units checked against the one unit
table (:mod:`sculptor.units`) and ranges enforced. Every failure is a :class:`OptionError` naming the
option and what to write instead."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sculptor import units
from sculptor.bounds import in_words, within
from sculptor.graph import Span
from sculptor.lang.diagnostics import did_you_mean
from sculptor.lang.values import ListVal, Quantity, RangeVal, RefVal, Text, TupleVal, Value, as_plain

REQUIRED = object()


class OptionError(Exception):
    def __init__(self, code: str, message: str, hint: str, span: Span):
        super().__init__(message)
        self.code, self.message, self.hint, self.span = code, message, hint, span


TYPES = ("period", "time", "level", "number", "int", "string", "pin", "range", "position", "ref", "refs", "choice", "any")
"""The types an option may have (:func:`coerce` turns a written value into each)."""


@dataclass(frozen=True)
class Opt:
    """One option: its type, default, and the allowed interval."""

    name: str
    type: str  # one of TYPES
    default: Any = None
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] = ()

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def interval(self) -> str:
        return in_words(self.lo, self.hi, self.lo_open, self.hi_open)


def _fmt(v: Value) -> str:
    if isinstance(v, Quantity):
        return f"{v.value:g}{(' ' + v.unit) if v.unit else ''}"
    return repr(as_plain(v))


def _unit_error(opt: Opt, v: Quantity, expects: str) -> OptionError:
    return OptionError("E308", f"'{opt.name}' expects {expects}, not '{v.unit}'.",
                       f"Write '{opt.name}' as {expects}, e.g. {opt.name} = {_example(opt)}.", v.span)


def _example(opt: Opt) -> str:
    return {"period": "1 s", "time": "2 s", "level": "50 %", "int": "10", "number": "0.5"}.get(opt.type, "...")


def _check_interval(opt: Opt, x: float, span: Span) -> None:
    if math.isnan(x) or math.isinf(x):
        raise OptionError("E307", f"'{opt.name}' must be a finite number.", "Write a finite number.", span)
    if not within(x, opt.lo, opt.hi, opt.lo_open, opt.hi_open):
        raise OptionError("E307", f"'{opt.name}' must be {opt.interval()} (it is {x:g}).",
                          f"Change '{opt.name}' to a value {opt.interval()}.", span)


def _number(opt: Opt, v: Value, what: str = "a number") -> float:
    if isinstance(v, Quantity):
        return v.value
    raise OptionError("E311", f"'{opt.name}' expects {what}, not {_fmt(v)}.", f"Write e.g. {opt.name} = {_example(opt)}.", v.span)


def coerce(opt: Opt, v: Value) -> Any:
    """The plain value of option `opt` (seconds for times, 0..1 for levels)."""
    t = opt.type
    if t in ("time", "period"):
        x = _number(opt, v, "a time")
        unit = units.lookup(v.unit)
        if unit is not None and unit.dimension == "frequency" and t == "period":
            if x <= 0:
                raise OptionError("E307", f"'{opt.name}' must be a positive frequency.", "Write e.g. 2 Hz.", v.span)
            x = 1.0 / (x * unit.factor)
        elif v.unit is None or (unit is not None and unit.dimension == "time"):
            x *= unit.factor if unit is not None else 1.0
        else:
            raise _unit_error(opt, v, f"a time ({units.symbols('time')})"
                              + (f" or a frequency ({units.symbols('frequency')})" if t == "period" else ""))
        _check_interval(opt, x, v.span)
        return x
    if t == "level":
        x = _number(opt, v, "a level")
        unit = units.lookup(v.unit)
        if unit is not None and unit.dimension == "fraction":
            x *= unit.factor
        elif v.unit is not None:
            raise _unit_error(opt, v, "a level (0..1 or a percentage)")
        _check_interval(opt, x, v.span)
        return x
    if t in ("number", "int"):
        x = _number(opt, v, "a whole number" if t == "int" else "a number")
        if v.unit is not None:
            raise _unit_error(opt, v, "a plain number")
        if t == "int":
            if not float(x).is_integer():
                raise OptionError("E311", f"'{opt.name}' must be a whole number (it is {x:g}).", f"Write e.g. {opt.name} = {round(x)}.", v.span)
            x = int(x)
        _check_interval(opt, x, v.span)
        return x
    if t in ("string", "pin"):
        if isinstance(v, Text):
            return v.value
        if isinstance(v, Quantity) and v.unit is None and float(v.value).is_integer():
            return str(int(v.value))
        if t == "pin" and isinstance(v, RefVal) and len(v.parts) == 1:
            return v.parts[0]
        raise OptionError("E311", f"'{opt.name}' expects a quoted string, not {_fmt(v)}.", f'Write e.g. {opt.name} = "..." .', v.span)
    if t == "range":
        if isinstance(v, RangeVal):
            lo, hi = v.lo, v.hi
        elif isinstance(v, (TupleVal, ListVal)) and len(v.items) == 2:
            lo, hi = v.items
        else:
            raise OptionError("E311", f"'{opt.name}' expects a range like 0..4095, not {_fmt(v)}.", f"Write e.g. {opt.name} = 0..1.", v.span)
        a, b = _number(opt, lo), _number(opt, hi)
        if not a < b:
            raise OptionError("E307", f"'{opt.name}' must run from low to high ({a:g}..{b:g} is empty).", "Put the smaller number first.", v.span)
        return (float(a), float(b))
    if t == "position":
        if isinstance(v, TupleVal) and len(v.items) in (2, 3):
            xs = [float(_number(opt, x)) for x in v.items]
            return tuple(xs + [0.0] * (3 - len(xs)))
        raise OptionError("E311", f"'{opt.name}' expects a position (x, y) or (x, y, z) in metres, not {_fmt(v)}.",
                          f"Write e.g. {opt.name} = (0.5, 0, 2).", v.span)
    if t == "ref":
        if isinstance(v, RefVal):
            return v
        if isinstance(v, ListVal) and len(v.items) == 1 and isinstance(v.items[0], RefVal):
            return v.items[0]
        raise OptionError("E311", f"'{opt.name}' expects one name, not {_fmt(v)}.", f"Write e.g. {opt.name} = led.", v.span)
    if t == "refs":
        items = v.items if isinstance(v, ListVal) else (v,)
        for x in items:
            if not isinstance(x, RefVal):
                raise OptionError("E311", f"'{opt.name}' expects names, not {_fmt(x)}.", f"Write e.g. {opt.name} = [a, b].", x.span)
        return tuple(items)
    if t == "choice":
        word = v.parts[0] if isinstance(v, RefVal) and len(v.parts) == 1 else v.value if isinstance(v, Text) else None
        if word not in opt.choices:
            shown = word if word is not None else _fmt(v)
            raise OptionError("E307", f"'{opt.name}' must be one of {', '.join(opt.choices)}, not '{shown}'.",
                              f"Write one of: {', '.join(opt.choices)}." + (did_you_mean(word, opt.choices) if word else ""), v.span)
        return word
    return v


__all__ = ["Opt", "OptionError", "REQUIRED", "coerce"]
