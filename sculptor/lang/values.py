"""Evaluated values: what an expression means once template parameters and
loop variables are substituted. Names stay unbound (:class:`RefVal` keeps the
scope it was written in) until the name table binds them.

Values are never changed once made (the evaluator shares constant ones among
template instances), but they are slotted rather than frozen dataclasses: a
10,000-node sculpture makes half a million of them, and a frozen dataclass
takes three times as long to build."""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Union

from sculptor import units
from sculptor.graph import Span
from sculptor.lang import ast


@dataclass(slots=True)
class Quantity:
    value: float
    unit: str | None
    span: Span


@dataclass(slots=True)
class Text:
    value: str
    span: Span


@dataclass(slots=True)
class RefVal:
    parts: tuple[str, ...]
    scope: str
    span: Span

    @property
    def dotted(self) -> str:
        return ".".join(self.parts)


@dataclass(slots=True)
class ListVal:
    items: tuple[Value, ...]
    span: Span


@dataclass(slots=True)
class TupleVal:
    items: tuple[Value, ...]
    span: Span


@dataclass(slots=True)
class RangeVal:
    lo: Value
    hi: Value
    span: Span


@dataclass(slots=True)
class CallVal:
    name: str
    args: tuple[Value, ...]
    kwargs: Mapping[str, Value]
    span: Span


Value = Union[Quantity, Text, RefVal, ListVal, TupleVal, RangeVal, CallVal]


class EvalError(Exception):
    """An expression that cannot be evaluated; carries the span to blame."""

    def __init__(self, message: str, hint: str, span: Span):
        super().__init__(message)
        self.message, self.hint, self.span = message, hint, span


@dataclass(slots=True)
class Binding:
    """A template parameter or loop variable: its value and the scope it came from."""

    value: Value
    scope: str


def _finite(q: Quantity) -> Quantity:
    if not math.isfinite(q.value):
        raise EvalError("This number is too large to use.", "Write a number below 1e300.", q.span)
    return q


def _arith(op: str, a: Value, b: Value, span: Span) -> Value:
    result = _arith_raw(op, a, b, span)
    return _finite(result) if isinstance(result, Quantity) else result


def _arith_raw(op: str, a: Value, b: Value, span: Span) -> Value:
    if not (isinstance(a, Quantity) and isinstance(b, Quantity)):
        if op == "+" and isinstance(a, Text) and isinstance(b, Text):
            return Text(a.value + b.value, span)
        raise EvalError(f"'{op}' needs two numbers here.", "Use arithmetic only on numbers.", span)
    if op in "+-" and a.unit != b.unit and None not in (a.unit, b.unit):
        raise EvalError(f"Cannot add '{a.unit}' and '{b.unit}'.", "Write both values in the same unit.", span)
    unit = a.unit or b.unit
    if op == "+":
        return Quantity(a.value + b.value, unit, span)
    if op == "-":
        return Quantity(a.value - b.value, unit, span)
    if op == "*":
        return Quantity(a.value * b.value, unit, span)
    if b.value == 0:
        raise EvalError(f"Division by zero in '{op}'.", "Check the values of the parameters used here.", span)
    if op == "/":
        return Quantity(a.value / b.value, unit, span)
    return Quantity(a.value % b.value, unit, span)


_INTERP = re.compile(r"\{([^{}]*)\}")


@functools.lru_cache(maxsize=4096)
def _split(text: str) -> tuple[str, ...]:
    """A string's literal parts and the sources of its `{...}` in between: (text, source, text, ...)."""
    return tuple(_INTERP.split(text))


def _constant(e: ast.Expr) -> bool:
    """Whether `e` means the same wherever it is written: numbers and what is built
    from them alone (no names, no strings, which may interpolate)."""
    if isinstance(e, (ast.Number, ast.Hex)):
        return True
    if isinstance(e, (ast.ListExpr, ast.TupleExpr)):
        return all(_constant(x) for x in e.items)
    if isinstance(e, ast.Range):
        return _constant(e.lo) and _constant(e.hi)
    if isinstance(e, ast.BinOp):
        return _constant(e.left) and _constant(e.right)
    if isinstance(e, ast.Neg):
        return _constant(e.operand)
    if isinstance(e, ast.Call):
        return all(_constant(a.value) for a in e.args)
    return False


Compiled = Callable[["Evaluator"], "Value"]
"""An expression made a function of the environment it is evaluated in."""


def _compile(e: ast.Expr) -> Compiled:
    """`e` as a function of the evaluator, built once and run for every template instance and
    loop turn: the walk over the tree and the choice of each node's rule happen once. A constant
    is evaluated here, once (it reads nothing of the evaluator); its error, if any, is raised
    here and again at every later evaluation, as nothing is kept."""
    fn = _COMPILE[type(e)](e)
    if _constant(e):
        value = fn(None)  # type: ignore[arg-type]  # a constant reads nothing of the evaluator
        return lambda ev: value
    return fn


def _compile_number(e: ast.Number) -> Compiled:
    unit = units.lookup(e.unit)  # the parser let no unknown unit through
    value = _finite(Quantity(e.value, unit.symbol if unit is not None else None, e.span))
    return lambda ev: value


def _compile_hex(e: ast.Hex) -> Compiled:
    value = Quantity(float(e.value), None, e.span)
    return lambda ev: value


def _compile_string(e: ast.String) -> Compiled:
    text, span = e.value, e.span
    if len(_split(text)) == 1:
        value = Text(text, span)
        return lambda ev: value
    return lambda ev: Text(ev.interpolate(text, span), span)


def _compile_ref(e: ast.Ref) -> Compiled:
    parts, span = e.parts, e.span
    return lambda ev: ev.ref(parts, span)


def _compile_call(e: ast.Call) -> Compiled:
    name, span = e.name, e.span
    args = tuple(_compile(a.value) for a in e.args if a.name is None)
    kwargs = tuple((a.name, _compile(a.value)) for a in e.args if a.name is not None)
    return lambda ev: CallVal(name, tuple([f(ev) for f in args]), {k: f(ev) for k, f in kwargs}, span)


def _compile_items(make: type, e: ast.ListExpr | ast.TupleExpr) -> Compiled:
    items, span = tuple(map(_compile, e.items)), e.span
    return lambda ev: make(tuple([f(ev) for f in items]), span)


def _compile_range(e: ast.Range) -> Compiled:
    lo, hi, span = _compile(e.lo), _compile(e.hi), e.span
    return lambda ev: RangeVal(lo(ev), hi(ev), span)


def _compile_binop(e: ast.BinOp) -> Compiled:
    op, left, right, span = e.op, _compile(e.left), _compile(e.right), e.span
    return lambda ev: _arith(op, left(ev), right(ev), span)


def _negate(v: Value, span: Span) -> Value:
    if not isinstance(v, Quantity):
        raise EvalError("'-' needs a number here.", "Negate only numbers.", span)
    return Quantity(-v.value, v.unit, span)


def _compile_neg(e: ast.Neg) -> Compiled:
    operand, span = _compile(e.operand), e.span
    return lambda ev: _negate(operand(ev), span)


_COMPILE: dict[type, Callable[[Any], Compiled]] = {
    ast.Number: _compile_number, ast.Hex: _compile_hex, ast.String: _compile_string, ast.Ref: _compile_ref,
    ast.Call: _compile_call, ast.ListExpr: functools.partial(_compile_items, ListVal),
    ast.TupleExpr: functools.partial(_compile_items, TupleVal), ast.Range: _compile_range,
    ast.BinOp: _compile_binop, ast.Neg: _compile_neg,
}


class Evaluator:
    """Evaluates expressions in one environment (parameters, loop variables, scope).

    A template's body is evaluated once per instance, so each expression is
    compiled once (:func:`_compile`) into `memo`, which an evaluator shares with
    its children: by the expression's identity, its function and whether it is
    a constant."""

    def __init__(self, env: Mapping[str, Binding], scope: str, parse_expr, memo: dict | None = None):
        self.env, self.scope, self.parse_expr = env, scope, parse_expr
        self.memo: dict[int, tuple[ast.Expr, Compiled, bool]] = {} if memo is None else memo

    def child(self, env: Mapping[str, Binding] | None = None, scope: str | None = None) -> Evaluator:
        return Evaluator({**self.env, **(env or {})}, self.scope if scope is None else scope, self.parse_expr, self.memo)

    def interpolate(self, text: str, span: Span) -> str:
        """Replace every `{expr}` in a string by its value."""
        parts = _split(text)
        if len(parts) == 1:
            return text
        out = list(parts)
        for i in range(1, len(parts), 2):
            out[i] = self.piece(parts[i], span)
        return "".join(out)

    def piece(self, source: str, span: Span) -> str:
        """The text of one `{source}` of a string at `span`."""
        expr = self.parse_expr(source, span)
        if isinstance(expr, ast.Ref) and expr.parts[0] not in self.env:
            raise EvalError(f"'{expr.parts[0]}' in '{{{source}}}' is not a template parameter or loop variable.",
                            "Only parameters and loop variables can be written inside '{ }'.", span)
        value = self.eval(expr)
        if isinstance(value, Quantity):
            v = value.value
            return str(int(v)) if float(v).is_integer() else repr(v)
        if isinstance(value, Text):
            return value.value
        if isinstance(value, RefVal):
            return value.dotted
        raise EvalError(f"'{{{source}}}' is not a number, name or string.",
                        "Interpolate only numbers, names and strings into a string.", span)

    def constant(self, e: ast.Expr) -> bool:
        """Whether `e`, evaluated before, has the same value wherever it is written."""
        entry = self.memo.get(id(e))
        return entry is not None and entry[0] is e and entry[2]

    def eval(self, e: ast.Expr) -> Value:
        """The value of expression `e` here."""
        entry = self.memo.get(id(e))
        if entry is None or entry[0] is not e:
            entry = self.memo[id(e)] = (e, _compile(e), _constant(e))
        return entry[1](self)

    def call(self, name: str, args: tuple[ast.Arg, ...], span: Span) -> CallVal:
        """The value of a call written as a statement (``random(...)``), without an expression to keep."""
        return CallVal(name, tuple(self.eval(a.value) for a in args if a.name is None),
                       {a.name: self.eval(a.value) for a in args if a.name is not None}, span)

    def ref(self, parts: tuple[str, ...], span: Span) -> Value:
        """A name: a parameter's value (extended by the rest of the path) or an unbound name."""
        bound = self.env.get(parts[0])
        if bound is None:
            return RefVal(parts, self.scope, span)
        value, rest = bound.value, parts[1:]
        if not rest:
            return value
        if isinstance(value, RefVal):
            return RefVal(value.parts + rest, value.scope, span)
        if isinstance(value, Text):
            return RefVal(tuple(value.value.split(".")) + rest, bound.scope, span)
        raise EvalError(f"'{parts[0]}' is a value, so '{'.'.join(parts)}' names nothing.",
                        f"Pass a name for '{parts[0]}' to use it as a prefix.", span)


def as_plain(v: Value) -> Any:
    """A value as plain Python data (numbers lose their unit), for messages and defaults."""
    if isinstance(v, Quantity):
        return v.value
    if isinstance(v, Text):
        return v.value
    if isinstance(v, RefVal):
        return v.dotted
    if isinstance(v, (ListVal, TupleVal)):
        return tuple(as_plain(x) for x in v.items)
    if isinstance(v, RangeVal):
        return (as_plain(v.lo), as_plain(v.hi))
    return v.name
