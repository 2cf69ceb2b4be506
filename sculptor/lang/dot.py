"""Draw a runtime graph with Graphviz (`sculptor graph`).

Behaviour nodes are boxes grouped by cluster; the sensors they read are
ellipses (a sensor shared by several nodes is drawn once with an edge to
each reader) and the actuators they write are octagons; links between nodes
(virtual inputs) are bold blue arrows from source to destination. DOT text
needs nothing installed; SVG and PNG are rendered by Graphviz's `dot`.
"""

from __future__ import annotations

import shutil
import subprocess
from collections import defaultdict

from sculptor.errors import UserError
from sculptor.graph import Graph

FORMATS = ("dot", "svg", "png")


class GraphvizError(UserError):
    """Graphviz is missing or failed; the message says what to do."""


def _id(name: str) -> str:
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(graph: Graph) -> str:
    """The graph as DOT text: clusters, nodes, shared sensors, actuators and links."""
    device_of = {c.name: c.device for c in graph.channels}
    direction = {c.name: c.direction for c in graph.channels}
    cluster_of_board = {b.name: b.cluster for b in graph.boards}
    cluster_of_device = {d.name: cluster_of_board.get(d.board) for d in graph.devices}

    members: dict[str | None, list[str]] = defaultdict(list)
    edges: list[str] = []
    channels_used: set[str] = set()
    for node in graph.nodes:
        engines = "+".join(e for e, present in (("cbla", node.cbla), ("prescribed", node.prescribed)) if present)
        label = f"{node.name}\n{node.kind}, {node.period:g} s, {engines or 'no engine'}"
        members[node.cluster].append(f"{_id('node:' + node.name)} [shape=box, style=rounded, label={_id(label)}]")
        for name in node.inputs:
            if name.startswith("node:"):
                continue  # virtual inputs are drawn as links
            channels_used.add(name)
            edges.append(f"{_id(name)} -> {_id('node:' + node.name)} [color=gray40]")
        channels_used.add(node.output)
        via = f" [label={_id(node.driver)}, fontsize=9]" if node.driver else ""
        edges.append(f"{_id('node:' + node.name)} -> {_id(node.output)}{via}")
    for name in sorted(channels_used):
        shape = "ellipse" if direction.get(name) == "input" else "octagon"
        members[cluster_of_device.get(device_of.get(name))].append(f"{_id(name)} [shape={shape}, fontsize=10]")
    for link in graph.links:
        edges.append(f"{_id('node:' + link.source)} -> {_id('node:' + link.destination)} "
                     "[color=blue, penwidth=1.6, constraint=false]")

    boards_of = {c.name: c.boards for c in graph.clusters}
    lines = [f"digraph {_id(graph.sculpture)} {{", "  rankdir=LR;", "  node [fontname=Helvetica];"]
    for cluster in sorted(members, key=lambda c: (c is None, c or "")):
        body = members[cluster]
        if cluster is None:
            lines += [f"  {m};" for m in body]
            continue
        boards = ", ".join(boards_of.get(cluster, ()))
        title = f"{cluster} ({boards})" if boards else cluster
        lines.append(f"  subgraph {_id('cluster_' + cluster)} {{")
        lines.append(f"    label={_id(title)}; style=rounded; color=gray60;")
        lines += [f"    {m};" for m in body]
        lines.append("  }")
    lines += [f"  {e};" for e in edges]
    lines.append("}")
    return "\n".join(lines) + "\n"


def render(graph: Graph, fmt: str) -> bytes:
    """The graph drawn as `fmt` ("dot", "svg" or "png").

    Raises
    ------
    GraphvizError
        When `fmt` needs Graphviz and `dot` is not installed or fails.
    """
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")
    text = to_dot(graph)
    if fmt == "dot":
        return text.encode()
    dot = shutil.which("dot")
    if dot is None:
        raise GraphvizError(f"Graphviz's `dot` is needed to draw {fmt.upper()} and is not installed. "
                            "Install Graphviz (Debian/Ubuntu: apt-get install graphviz; macOS: brew install graphviz), "
                            "or use --format dot and render it elsewhere.")
    proc = subprocess.run([dot, f"-T{fmt}"], input=text.encode(), capture_output=True, check=False)
    if proc.returncode != 0:
        raise GraphvizError(f"Graphviz failed to draw the graph: {proc.stderr.decode(errors='replace').strip()}")
    return proc.stdout
