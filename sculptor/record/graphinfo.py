"""What the recorder and the analysis need from a stored graph: the sculpture's name, clusters and positions.

Read from the graph's canonical JSON (see ``sculptor/graph.py``) so the
recorder never imports the compiler; unknown shapes simply give no entries.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any


def _nodes(graph_json: str | None) -> Iterator[tuple[str, dict[str, Any]]]:
    if not graph_json:
        return
    graph = json.loads(graph_json)
    nodes = graph.get("nodes", []) if isinstance(graph, dict) else []
    if isinstance(nodes, dict):
        nodes = [dict(v, name=k) if isinstance(v, dict) else {"name": k} for k, v in nodes.items()]
    for node in nodes:
        if isinstance(node, dict) and isinstance(node.get("name"), str):
            yield node["name"], node


def node_clusters(graph_json: str | None) -> dict[str, str]:
    """Node name -> cluster (or board) name, for the nodes whose graph entry names one."""
    out = {}
    for name, node in _nodes(graph_json):
        cluster = node.get("cluster") or node.get("board")
        if isinstance(cluster, str):
            out[name] = cluster
    return out


def node_positions(graph_json: str | None) -> dict[str, tuple[float, ...]]:
    """Node name -> position, for the nodes whose graph entry has one."""
    out = {}
    for name, node in _nodes(graph_json):
        pos = node.get("position")
        if isinstance(pos, (list, tuple)) and pos and all(isinstance(v, (int, float)) for v in pos):
            out[name] = tuple(float(v) for v in pos)
    return out


def sculpture_name(graph_json: str | None) -> str | None:
    """The name the sculpture declares (``sculpture "..."``), for figure titles; None if the graph has none."""
    graph = json.loads(graph_json) if graph_json else None
    name = graph.get("sculpture") if isinstance(graph, dict) else None
    return name if isinstance(name, str) and name else None


def channel_readers(graph_json: str | None) -> dict[str, set[str]]:
    """Input channel -> the nodes that read it: as a CBLA sensor or in a prescribed rule's comparison
    (the nodes whose output may answer what the channel sees)."""
    out: dict[str, set[str]] = {}
    for name, node in _nodes(graph_json):
        read = list(node.get("inputs") or ())
        for rule in (node.get("prescribed") or {}).get("rules") or ():
            trigger = rule.get("trigger") or {}
            for c in [*(trigger.get("on") or ()), *(trigger.get("off") or ()), *(rule.get("unless") or ())]:
                read.append(c.get("input"))
        for channel in read:
            if isinstance(channel, str):
                out.setdefault(channel, set()).add(name)
    return out
