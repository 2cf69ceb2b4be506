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
from typing import Any, Mapping, Union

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


_VARIES = object()  # memo entry of an expression whose value depends on where it is evaluated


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


class Evaluator:
    """Evaluates expressions in one environment (parameters, loop variables, scope).

    A template's body is evaluated once per instance, so the value of each
    constant expression (``range = 0..4095``, ``2 s``) is remembered in `memo`,
    which an evaluator shares with its children (values are immutable)."""

    def __init__(self, env: Mapping[str, Binding], scope: str, parse_expr, memo: dict | None = None):
        self.env, self.scope, self.parse_expr = env, scope, parse_expr
        self.memo: dict[int, tuple[ast.Expr, Any]] = {} if memo is None else memo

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
        return entry is not None and entry[0] is e and entry[1] is not _VARIES

    def eval(self, e: ast.Expr) -> Value:
        """The value of expression `e` here."""
        entry = self.memo.get(id(e))
        if entry is not None and entry[0] is e and entry[1] is not _VARIES:
            return entry[1]
        value = _EVAL[type(e)](self, e)
        if entry is None or entry[0] is not e:
            self.memo[id(e)] = (e, value if _constant(e) else _VARIES)
        return value

    def _number(self, e: ast.Number) -> Value:
        unit = units.lookup(e.unit)  # the parser let no unknown unit through
        return _finite(Quantity(e.value, unit.symbol if unit is not None else None, e.span))

    def _hex(self, e: ast.Hex) -> Value:
        return Quantity(float(e.value), None, e.span)

    def _string(self, e: ast.String) -> Value:
        return Text(self.interpolate(e.value, e.span), e.span)

    def _ref(self, e: ast.Ref) -> Value:
        return self.ref(e.parts, e.span)

    def _call(self, e: ast.Call) -> Value:
        args = tuple(self.eval(a.value) for a in e.args if a.name is None)
        kwargs = {a.name: self.eval(a.value) for a in e.args if a.name is not None}
        return CallVal(e.name, args, kwargs, e.span)

    def _list(self, e: ast.ListExpr) -> Value:
        return ListVal(tuple(self.eval(x) for x in e.items), e.span)

    def _tuple(self, e: ast.TupleExpr) -> Value:
        return TupleVal(tuple(self.eval(x) for x in e.items), e.span)

    def _range(self, e: ast.Range) -> Value:
        return RangeVal(self.eval(e.lo), self.eval(e.hi), e.span)

    def _binop(self, e: ast.BinOp) -> Value:
        return _arith(e.op, self.eval(e.left), self.eval(e.right), e.span)

    def _neg(self, e: ast.Neg) -> Value:
        v = self.eval(e.operand)
        if not isinstance(v, Quantity):
            raise EvalError("'-' needs a number here.", "Negate only numbers.", e.span)
        return Quantity(-v.value, v.unit, e.span)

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


_EVAL = {ast.Number: Evaluator._number, ast.Hex: Evaluator._hex, ast.String: Evaluator._string, ast.Ref: Evaluator._ref,
         ast.Call: Evaluator._call, ast.ListExpr: Evaluator._list, ast.TupleExpr: Evaluator._tuple,
         ast.Range: Evaluator._range, ast.BinOp: Evaluator._binop, ast.Neg: Evaluator._neg}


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
