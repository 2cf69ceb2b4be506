"""The resolved sculpture: every include, template and loop expanded into a
flat, ordered table of declarations with qualified names. Values are
evaluated but names are not yet bound (see :mod:`sculptor.lang.names`).
Like the values, the records are slotted dataclasses that are never changed
once made (not frozen ones, which are slow to build by the hundred thousand)."""

from __future__ import annotations

from dataclasses import dataclass, field

from sculptor.graph import Span
from sculptor.lang.values import CallVal, RefVal, Value


@dataclass(slots=True)
class RProp:
    key: str
    value: Value
    key_span: Span
    span: Span


@dataclass(slots=True)
class RCond:
    ref: RefVal
    op: str
    value: Value
    span: Span


@dataclass(slots=True)
class RClause:
    word: str
    value: Value | None
    span: Span


@dataclass(slots=True)
class RAction:
    clauses: tuple[RClause, ...]
    span: Span


@dataclass(slots=True)
class RRule:
    when: tuple[RCond, ...]
    until: tuple[RCond, ...]
    unless: tuple[RCond, ...]
    action: RAction
    span: Span


@dataclass(slots=True)
class RRandom:
    call: CallVal
    action: RAction | None
    span: Span


@dataclass
class RSection:
    """A `cbla { }`, `prescribed { }` or profile kind block."""

    name: str
    span: Span
    props: dict[str, RProp] = field(default_factory=dict)
    sections: dict[str, RSection] = field(default_factory=dict)
    rules: list[RRule] = field(default_factory=list)
    otherwise: RAction | None = None
    randoms: list[RRandom] = field(default_factory=list)


@dataclass
class Entity:
    """One declaration (board, device, driver, node, cluster, activity)."""

    kind: str
    name: str
    scope: str
    cluster: str | None
    hint: str | None
    span: Span
    name_span: Span
    props: dict[str, RProp] = field(default_factory=dict)
    sections: dict[str, RSection] = field(default_factory=dict)


@dataclass(slots=True)
class RLink:
    source: RefVal
    destination: RefVal
    link_set: str
    span: Span


@dataclass(slots=True)
class RGenerator:
    link_set: str
    call: CallVal
    span: Span


@dataclass
class Resolved:
    sculpture: str
    path: str = ""  # the main file
    header: dict[str, RProp] = field(default_factory=dict)
    entities: dict[str, Entity] = field(default_factory=dict)
    links: list[RLink] = field(default_factory=list)
    generators: list[RGenerator] = field(default_factory=list)
    link_sets: list[str] = field(default_factory=list)
    profiles: dict[str, RSection] = field(default_factory=dict)
