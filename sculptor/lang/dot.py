"""Draw a runtime graph with Graphviz (`sculptor graph`).

Behaviour nodes are boxes grouped by cluster; the sensors they read are
ellipses (a sensor shared by several nodes is drawn once with an edge to
each reader) and the actuators they write are octagons; links between nodes
(virtual inputs) are bold blue arrows from source to destination. A legend
in the drawing says what each shape and edge colour means.

The clusters stand left to right in declaration order, as a sculpture's
clusters usually hang in a row (the test bed's four): each cluster is three
columns, sensors, nodes, actuators, and an invisible edge puts the next
cluster's columns after this one's. Stacking them instead (Graphviz's own
choice) drew the test bed as a 779 x 4656 px column. Inside a cluster box a
name loses its cluster prefix, which the box's title carries.

DOT text needs nothing installed; SVG and PNG are rendered by Graphviz's `dot`.
"""

from __future__ import annotations

import shutil
import subprocess
from collections import defaultdict

from sculptor.errors import UserError
from sculptor.graph import Graph

FORMATS = ("dot", "svg", "png")

#: Edge styles, one home for the drawing and its legend.
_READS = "color=gray40"
_WRITES = "color=black"
_LINKS = "color=blue, penwidth=1.6, arrowsize=0.7"
#: Columns of a cluster, left to right.
_COLUMNS = ("sensors", "nodes", "actuators")


class GraphvizError(UserError):
    """Graphviz is missing or failed; the message says what to do."""


def _id(name: str) -> str:
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _short(name: str, cluster: str | None) -> str:
    """``name`` without its cluster's prefix (the cluster box's title says it)."""
    prefix = f"{cluster}."
    return name[len(prefix):] if cluster and name.startswith(prefix) else name


#: A cluster's columns, left to right: member id -> its attributes, per column.
_Columns = dict[str, dict[str, str]]


def to_dot(graph: Graph) -> str:
    """The graph as DOT text: clusters in a row, nodes, shared sensors, actuators, links and a legend."""
    device_of = {c.name: c.device for c in graph.channels}
    direction = {c.name: c.direction for c in graph.channels}
    cluster_of_board = {b.name: b.cluster for b in graph.boards}
    cluster_of_device = {d.name: cluster_of_board.get(d.board) for d in graph.devices}

    columns: dict[str | None, _Columns] = defaultdict(lambda: {c: {} for c in _COLUMNS})
    edges: list[str] = []
    channels_used: set[str] = set()
    for node in graph.nodes:
        engines = "+".join(e for e, present in (("cbla", node.cbla), ("prescribed", node.prescribed)) if present)
        label = f"{_short(node.name, node.cluster)}\n{node.kind}, {node.period:g} s, {engines or 'no engine'}"
        columns[node.cluster]["nodes"][_id("node:" + node.name)] = f"shape=box, style=rounded, label={_id(label)}"
        for name in node.inputs:
            if name.startswith("node:"):
                continue  # virtual inputs are drawn as links
            channels_used.add(name)
            edges.append(f"{_id(name)} -> {_id('node:' + node.name)} [{_READS}]")
        channels_used.add(node.output)
        via = f", label={_id(_short(node.driver, node.cluster))}, fontsize=9" if node.driver else ""
        edges.append(f"{_id('node:' + node.name)} -> {_id(node.output)} [{_WRITES}{via}]")
    for name in sorted(channels_used):
        cluster = cluster_of_device.get(device_of.get(name))
        column, shape = ("sensors", "ellipse") if direction.get(name) == "input" else ("actuators", "octagon")
        columns[cluster][column][_id(name)] = f"shape={shape}, fontsize=10, label={_id(_short(name, cluster))}"
    reads = any(_READS in e for e in edges)
    for link in graph.links:
        edges.append(f"{_id('node:' + link.source)} -> {_id('node:' + link.destination)} [{_LINKS}, constraint=false]")

    boards_of = {c.name: c.boards for c in graph.clusters}
    lines = [f"digraph {_id(graph.sculpture)} {{", "  rankdir=LR; newrank=true; nodesep=0.12; ranksep=0.45;",
             f"  label={_id(graph.sculpture)}; labelloc=t; fontsize=20; fontname=Helvetica;",
             "  node [fontname=Helvetica]; edge [fontname=Helvetica];"]
    lines += [f"  {m} [{attrs}];" for column in columns.pop(None, {}).values() for m, attrs in column.items()]
    declared = [c.name for c in graph.clusters if c.name in columns]
    clusters = declared + sorted(set(columns) - set(declared))
    for cluster in clusters:
        boards = ", ".join(boards_of.get(cluster, ()))
        title = f"{cluster} ({boards})" if boards else cluster
        lines += [f"  subgraph {_id('cluster_' + cluster)} {{",
                  f"    label={_id(title)}; style=rounded; color=gray60; fontsize=16;"]
        for members in columns[cluster].values():
            if members:
                lines.append("    { rank=same; " + " ".join(f"{m} [{attrs}];" for m, attrs in members.items()) + " }")
        lines.append("  }")
    lines += [f"  {e};" for e in edges + _row([columns[c] for c in clusters])]
    lines += _legend(reads=reads, links=bool(graph.links))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _row(clusters: list[_Columns]) -> list[str]:
    """Invisible edges from each cluster's last column to the next cluster's first: the clusters in a row.

    Weight 0: the edge only orders the columns and does not pull the two
    clusters to the height of its ends (which drew them as a staircase).
    """
    def first(columns: _Columns, order: tuple[str, ...]) -> str:
        return next(next(iter(columns[c])) for c in order if columns[c])
    return [f"{first(a, _COLUMNS[::-1])} -> {first(b, _COLUMNS)} [style=invis, weight=0]"
            for a, b in zip(clusters, clusters[1:])]


def _legend(*, reads: bool, links: bool) -> list[str]:
    """A small cluster naming the shapes and the edge colours the drawing uses."""
    items = ['"legend:node" [shape=box, style=rounded, fontsize=11, label="node\\nkind, period, engines"]',
             '"legend:actuator" [shape=octagon, fontsize=10, label="actuator"]']
    edges = [f'"legend:node" -> "legend:actuator" [{_WRITES}, label="writes (label: its driver)", fontsize=9]']
    if reads:
        items.append('"legend:sensor" [shape=ellipse, fontsize=10, label="sensor"]')
        edges.append(f'"legend:sensor" -> "legend:node" [{_READS}, label="reads", fontsize=9]')
    if links:
        items.append('"legend:source" [shape=box, style=rounded, fontsize=11, label="another node"]')
        edges.append(f'"legend:source" -> "legend:node" [{_LINKS}, label="link: its output is a virtual input",'
                     ' fontsize=9, fontcolor=blue]')
    return (['  subgraph "cluster_legend" {', '    label="legend"; style="rounded,dashed"; color=gray60; fontsize=12;']
            + [f"    {m};" for m in items + edges] + ["  }"])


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
