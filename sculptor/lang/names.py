"""Name binding: which declaration a name written in some scope refers to.

A name is looked up from the scope it was written in outwards (instance,
cluster, top level), like nested blocks in most languages; `acc.x` names
axis x of accelerometer `acc`. The table is built once from the resolved
declarations; bindings are kept in a side table, the tree is never changed.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from sculptor import devices
from sculptor.lang.diagnostics import did_you_mean
from sculptor.lang.model import Entity
from sculptor.lang.values import RefVal


@dataclass(frozen=True)
class Target:
    """What a name means: a declaration and, for an accelerometer, one axis."""

    entity: Entity
    axis: str | None = None


@functools.lru_cache(maxsize=4096)
def _scopes(scope: str) -> tuple[str, ...]:
    """`scope` and the scopes around it, innermost first ("a.b", "a", "")."""
    parts = scope.split(".") if scope else []
    return tuple(".".join(parts[:i]) for i in range(len(parts), -1, -1))


_UNSEEN = object()


class NameTable:
    def __init__(self, entities: dict[str, Entity]):
        self.entities = entities
        self.bound: dict[tuple[str, tuple[str, ...]], Target | None] = {}

    def lookup(self, ref: RefVal) -> Target | None:
        key = (ref.scope, ref.parts)
        found = self.bound.get(key, _UNSEEN)
        if found is _UNSEEN:
            found = self.bound[key] = self._find(ref)
        return found

    def _find(self, ref: RefVal) -> Target | None:
        dotted = ref.dotted
        for prefix in _scopes(ref.scope):
            name = f"{prefix}.{dotted}" if prefix else dotted
            ent = self.entities.get(name)
            if ent is not None:
                return Target(ent)
            head, _, axis = name.rpartition(".")
            ent = self.entities.get(head)
            if ent is not None and ent.kind in devices.KINDS and axis in devices.kind(ent.kind).axes:
                return Target(ent, axis)
        return None

    def suggestion(self, ref: RefVal, kinds: tuple[str, ...] | None = None) -> str:
        """' Did you mean ...?' among the names visible from the reference's scope."""
        visible = set()
        for prefix in _scopes(ref.scope):
            start = f"{prefix}." if prefix else ""
            for name, ent in self.entities.items():
                if name.startswith(start) and (kinds is None or ent.kind in kinds):
                    visible.add(name[len(start):])
        return did_you_mean(ref.dotted, visible)
