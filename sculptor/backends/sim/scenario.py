"""Scenarios: what happens around the sculpture during a run, as plain frozen data.

Visitors on walking paths, objects held in front of named sensors, touches,
ambient light over time, engine switches at given times, and the run's
default duration or step count. :mod:`scenario_file` reads them from TOML
(format in docs/simulation.md); :meth:`Scenario.validate_against` checks the
names in one against a compiled graph. The physics reads visitors, objects,
touches and ambient light; the runtime applies ``switches``, ``duration``
and ``steps``.
"""

from __future__ import annotations

import dataclasses
import difflib
from dataclasses import dataclass, field
from typing import Any

from sculptor import devices
from sculptor.backends.sim.from_graph import unit_of
from sculptor.contracts.switching import ALL, scope, scope_nodes
from sculptor.errors import UserError


@dataclass(frozen=True)
class Problem:
    """One thing wrong in a scenario: where, what, and how to fix it."""

    where: str
    message: str
    hint: str = ""
    line: int | None = None

    def render(self, file: str | None) -> str:
        """``file:line: where: message. hint``"""
        place = f"{file or '<scenario>'}{f':{self.line}' if self.line else ''}"
        text = f"{place}: {self.where}: {self.message}" if self.where else f"{place}: {self.message}"
        return f"{text}. {self.hint}" if self.hint else text


class ScenarioError(UserError, ValueError):
    """A scenario that cannot be used; ``problems`` lists everything wrong."""

    def __init__(self, problems: list[Problem], file: str | None = None) -> None:
        self.problems = problems
        self.file = file
        super().__init__("\n".join(p.render(file) for p in problems))


@dataclass(frozen=True)
class Waypoint:
    """Where a visitor is at time ``at``: plan x, y in metres, or ``distance`` m in front of ``near``."""

    at: float
    x: float | None = None
    y: float | None = None
    near: str | None = None
    distance: float = 0.3


@dataclass(frozen=True)
class Visitor:
    """A person walking a path; present from the first waypoint's time to the last's."""

    name: str
    path: tuple[Waypoint, ...]
    radius: float | None = None


@dataclass(frozen=True)
class PlacedObject:
    """An object held ``distance`` m in front of IR sensor ``sensor`` from ``start`` to ``end``."""

    sensor: str
    start: float
    end: float
    distance: float = 0.1
    radius: float | None = None


@dataclass(frozen=True)
class Touch:
    """A visitor shaking Fin ``unit`` (its accelerometer) by ``strength`` g from ``start`` to ``end``."""

    unit: str
    start: float
    end: float
    strength: float | None = None


@dataclass(frozen=True)
class AmbientChange:
    """Ambient light moves to ``lux`` starting at ``at`` over ``over`` seconds (0: a step)."""

    at: float
    lux: float
    over: float = 0.0


@dataclass(frozen=True)
class Ambient:
    """Ambient light in lux over time: ``lux`` from the start, then each change in turn."""

    lux: float | None = None
    changes: tuple[AmbientChange, ...] = ()


@dataclass(frozen=True)
class EngineSwitch:
    """At ``at`` seconds switch ``target`` ("all", a cluster or a node) to ``engine``."""

    at: float
    target: str
    engine: str


@dataclass(frozen=True)
class Scenario:
    """Everything a scenario file says, as plain data (times in seconds, distances in metres)."""

    name: str = "empty"
    description: str = ""
    duration: float | None = None
    steps: int | None = None
    visitors: tuple[Visitor, ...] = ()
    objects: tuple[PlacedObject, ...] = ()
    touches: tuple[Touch, ...] = ()
    ambient: Ambient = field(default_factory=Ambient)
    switches: tuple[EngineSwitch, ...] = ()
    source: str | None = None
    lines: dict[str, int] = field(default_factory=dict, compare=False, repr=False)
    """Line of each key path in the source file, for messages."""

    def validate_against(self, graph: Any) -> None:
        """Check every name against a compiled :class:`sculptor.graph.Graph`.

        Raises
        ------
        ScenarioError
            Listing each unknown sensor, unit, cluster or node with a
            "did you mean" suggestion, and switches to an engine a node lacks.
        """
        problems = [dataclasses.replace(p, line=line_of(self.lines, p.where)) for p in _name_problems(self, graph)]
        if problems:
            raise ScenarioError(problems, self.source)


def suggest(name: str, known: list[str] | tuple[str, ...]) -> str:
    """A "did you mean" hint, or a hint listing a few known names."""
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
    if close:
        return f"did you mean '{close[0]}'?"
    sample = ", ".join(f"'{k}'" for k in sorted(known)[:6])
    return f"known names include {sample}" if sample else "nothing of that kind is declared"


def line_of(lines: dict[str, int], where: str) -> int | None:
    """Line of the key path ``where`` or of its nearest enclosing key or table."""
    key = where
    while key:
        if key in lines:
            return lines[key]
        key = key[: key.rindex("[")] if key.endswith("]") else key.rpartition(".")[0]
    return None


def _name_problems(scenario: Scenario, graph: Any) -> list[Problem]:
    """Every problem with the names in ``scenario``, in file order."""
    ir = [d.name for d in graph.devices if devices.kind(d.kind).sim_role == "ir"]
    places = sorted(({d.name for d in graph.devices} | {unit_of(d.name) for d in graph.devices}) - {""})
    accelerometers = {d.name: unit_of(d.name) for d in graph.devices if devices.kind(d.kind).sim_role == "fin_sensor"}
    fins = sorted(set(accelerometers.values()) - {""})
    nodes = {n.name: n for n in graph.nodes}
    clusters = sorted(c.name for c in graph.clusters)
    problems: list[Problem] = []
    for i, v in enumerate(scenario.visitors, 1):
        for j, p in enumerate(v.path, 1):
            if p.near is not None and p.near not in places:
                problems.append(Problem(f"visitor[{i}].path[{j}].near", f"no device or unit '{p.near}'", suggest(p.near, places)))
    for i, o in enumerate(scenario.objects, 1):
        if o.sensor not in ir:
            problems.append(Problem(f"object[{i}].in_front_of", f"no IR proximity sensor '{o.sensor}'", suggest(o.sensor, ir)))
    for i, t in enumerate(scenario.touches, 1):
        if t.unit not in fins and t.unit not in accelerometers:
            problems.append(Problem(f"touch[{i}].fin", f"no Fin with an accelerometer called '{t.unit}'", suggest(t.unit, fins)))
    targets = [ALL, *clusters, *nodes]
    for i, s in enumerate(scenario.switches, 1):
        where = f"switch[{i}].target"
        if s.target not in targets:
            problems.append(Problem(where, f"no cluster or node '{s.target}'", suggest(s.target, targets)))
            continue
        covered = scope_nodes(graph, scope(s.target))
        lacking = [n for n in covered if getattr(nodes[n], s.engine) is None]
        if lacking and s.target in nodes:
            problems.append(Problem(where, f"node '{s.target}' has no {s.engine} engine",
                                    f"declare {s.engine} behaviour for it in the .sculpt file or switch another node"))
        elif lacking and len(lacking) == len(covered):
            problems.append(Problem(where, f"no node of '{s.target}' has a {s.engine} engine",
                                    f"declare {s.engine} behaviour in the .sculpt file"))
    return problems
