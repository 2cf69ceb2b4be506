"""Engine switches (thesis 4.1, 4.5.5): the engines, and the scopes a switch may name.

Shared by the runtime, which applies switches, and the scenario files of
the simulated sculpture, which name them. A switch only sets which engine a
node runs from its next tick on; the node keeps both engines, so CBLA
learning pauses while the prescribed engine runs and continues where it was
when switched back.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    from sculptor.graph import Graph

#: Every engine a node may run: the learner, the rules, or the learner with a reflex (docs/cbla.md "Reflex").
ENGINES = ("cbla", "prescribed", "hybrid")
EngineName = Literal["cbla", "prescribed", "hybrid"]
#: Who may set a node's output at a tick, in the order of their codes in packed tick rows (a tick record's
#: ``engine``): a hybrid node's ticks are its learner's (``cbla``) or its reflex's (``reflex``).
ACTORS = ("cbla", "prescribed", "reflex")
#: The word for the whole sculpture where a scope is written out (a scenario's switch ``target``).
ALL = "all"


class SwitchError(ValueError):
    """A switch names an engine or a scope that does not exist."""


@dataclass(frozen=True)
class Switch:
    """Switch ``scope`` to ``engine`` at run time ``time`` seconds.

    ``scope`` is None (the whole sculpture), a cluster name or a node name.
    """

    time: float
    engine: EngineName
    scope: str | None = None


def scope(target: str) -> str | None:
    """The scope a written ``target`` names: None for :data:`ALL`, else the cluster or node name."""
    return None if target == ALL else target


def scope_nodes(graph: Graph, scope: str | None) -> list[str]:
    """Names of the nodes a scope covers, in graph order.

    Raises
    ------
    SwitchError
        When ``scope`` is neither a cluster nor a node of ``graph``.
    """
    if scope is None:
        return [n.name for n in graph.nodes]
    clusters = {c.name for c in graph.clusters}
    if scope in clusters:
        return [n.name for n in graph.nodes if n.cluster == scope]
    names = [n.name for n in graph.nodes]
    if scope in names:
        return [scope]
    known = ", ".join(sorted(clusters)) or "none"
    raise SwitchError(f"switch scope {scope!r} is neither a cluster (clusters: {known}) nor a node of the sculpture")


def check_engine(engine: str) -> EngineName:
    """``engine`` if it names an engine, else a SwitchError naming the choices."""
    if engine not in ENGINES:
        raise SwitchError(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")
    return engine  # type: ignore[return-value]
