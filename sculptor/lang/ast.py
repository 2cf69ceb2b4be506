"""The syntax tree of a .sculpt file: frozen dataclasses, each with its span.

The tree is what was written, nothing more: no names are bound and no
defaults are filled in (that is the resolver's and the lowerer's job), so
the formatter can print it back faithfully.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from sculptor.graph import Span

# ---------------------------------------------------------------- expressions


@dataclass(frozen=True)
class Number:
    value: float
    unit: str | None
    text: str
    span: Span


@dataclass(frozen=True)
class Hex:
    value: int
    text: str
    span: Span


@dataclass(frozen=True)
class String:
    value: str
    span: Span


@dataclass(frozen=True)
class Ref:
    parts: tuple[str, ...]
    span: Span

    @property
    def dotted(self) -> str:
        return ".".join(self.parts)


@dataclass(frozen=True)
class Arg:
    name: str | None
    value: Expr
    span: Span


@dataclass(frozen=True)
class Call:
    name: str
    args: tuple[Arg, ...]
    span: Span


@dataclass(frozen=True)
class ListExpr:
    items: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True)
class TupleExpr:
    items: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True)
class Range:
    lo: Expr
    hi: Expr
    span: Span


@dataclass(frozen=True)
class BinOp:
    op: str
    left: Expr
    right: Expr
    span: Span


@dataclass(frozen=True)
class Neg:
    operand: Expr
    span: Span


Expr = Union[Number, Hex, String, Ref, Call, ListExpr, TupleExpr, Range, BinOp, Neg]

# ---------------------------------------------------------------- statements


@dataclass(frozen=True)
class Name:
    """A declared name: a plain word or a string with `{expr}` interpolation."""

    text: str
    quoted: bool
    span: Span


@dataclass(frozen=True)
class Prop:
    key: str
    value: Expr
    key_span: Span
    span: Span


@dataclass(frozen=True)
class Decl:
    kind: str
    name: Name
    hint: str | None
    body: tuple[Item, ...]
    kind_span: Span
    span: Span


@dataclass(frozen=True)
class Section:
    name: str
    body: tuple[Item, ...]
    span: Span


@dataclass(frozen=True)
class Sculpture:
    name: str
    body: tuple[Item, ...] | None
    span: Span


@dataclass(frozen=True)
class Include:
    path: str
    span: Span


@dataclass(frozen=True)
class Param:
    name: str
    default: Expr | None
    span: Span


@dataclass(frozen=True)
class Template:
    name: str
    params: tuple[Param, ...]
    body: tuple[Item, ...]
    span: Span


@dataclass(frozen=True)
class Use:
    template: str
    args: tuple[Arg, ...]
    alias: Name | None
    span: Span


@dataclass(frozen=True)
class Repeat:
    var: str
    over: Expr
    body: tuple[Item, ...]
    span: Span


@dataclass(frozen=True)
class Profile:
    name: str
    body: tuple[Item, ...]
    span: Span


@dataclass(frozen=True)
class Links:
    name: str
    body: tuple[Item, ...]
    span: Span


@dataclass(frozen=True)
class Link:
    left: tuple[Ref, ...]
    arrow: str
    right: tuple[Ref, ...]
    span: Span


@dataclass(frozen=True)
class Cond:
    ref: Ref
    op: str
    value: Expr
    span: Span


@dataclass(frozen=True)
class Clause:
    word: str
    value: Expr | None
    span: Span


@dataclass(frozen=True)
class ActionBlock:
    clauses: tuple[Clause, ...]
    span: Span


@dataclass(frozen=True)
class Rule:
    when: tuple[Cond, ...]
    until: tuple[Cond, ...]
    unless: tuple[Cond, ...]
    action: ActionBlock
    span: Span


@dataclass(frozen=True)
class Otherwise:
    action: ActionBlock
    span: Span


@dataclass(frozen=True)
class RandomStmt:
    args: tuple[Arg, ...]
    action: ActionBlock | None
    span: Span


Item = Union[
    Sculpture, Include, Template, Use, Repeat, Profile, Links, Decl, Section, Prop, Link, Rule, Otherwise, RandomStmt
]


@dataclass(frozen=True)
class Comment:
    text: str
    span: Span


@dataclass(frozen=True)
class File:
    path: str
    items: tuple[Item, ...]
    comments: tuple[Comment, ...]
    span: Span
