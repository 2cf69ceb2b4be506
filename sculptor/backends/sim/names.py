"""Checks the names a scenario uses against a compiled graph (sensors, Fins, clusters, nodes)."""

from __future__ import annotations

from typing import Any

from sculptor.backends.sim.from_graph import unit_of
from sculptor.backends.sim.scenario import ALL, Problem, Scenario, suggest
from sculptor.runtime.switching import scope_nodes


def check_names(scenario: Scenario, graph: Any) -> list[Problem]:
    """Every problem with the names in ``scenario``, in file order."""
    ir = [d.name for d in graph.devices if d.kind == "ir_proximity"]
    places = sorted(({d.name for d in graph.devices} | {unit_of(d.name) for d in graph.devices}) - {""})
    accelerometers = {d.name: unit_of(d.name) for d in graph.devices if d.kind == "accelerometer"}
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
        covered = scope_nodes(graph, None if s.target == ALL else s.target)
        lacking = [n for n in covered if getattr(nodes[n], s.engine) is None]
        if lacking and s.target in nodes:
            problems.append(Problem(where, f"node '{s.target}' has no {s.engine} engine",
                                    f"declare {s.engine} behaviour for it in the .sculpt file or switch another node"))
        elif lacking and len(lacking) == len(covered):
            problems.append(Problem(where, f"no node of '{s.target}' has a {s.engine} engine",
                                    f"declare {s.engine} behaviour in the .sculpt file"))
    return problems
