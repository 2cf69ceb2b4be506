"""From a runtime graph to index arrays: where every channel lives in the run's vectors.

The hot loop never looks a name up: every input channel and every node's
virtual output has a slot in one value vector, every actuator channel a slot
in one level vector, and boards, nodes and drivers hold integer index arrays
into them. Built once per run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sculptor.devices import sma_wire
from sculptor.graph import Graph, Node


class PlanError(ValueError):
    """The graph cannot be run as given (names the element and the fix)."""


@dataclass(frozen=True)
class BoardPlan:
    """One board's share of the vectors: what one exchange carries each way."""

    name: str
    inputs: tuple[str, ...]
    input_index: np.ndarray
    outputs: tuple[str, ...]
    output_index: np.ndarray


@dataclass(frozen=True)
class NodePlan:
    """Where one node reads and writes."""

    node: Node
    index: int
    sensor_index: np.ndarray  # slots in the value vector, CBLA order (inputs + linked)
    output_index: int  # slot in the level vector
    virtual_index: int  # slot of ``node:<name>`` in the value vector


@dataclass(frozen=True)
class Plan:
    """Every index the runtime needs, built from a graph by :func:`plan`."""

    graph: Graph
    values: tuple[str, ...]  # input channels, node:<name> per node, node:<activity> per cluster activity
    value_lo: np.ndarray
    value_span: np.ndarray  # hi - lo (1 for virtual inputs)
    levels: tuple[str, ...]  # actuator channels
    boards: tuple[BoardPlan, ...]
    nodes: tuple[NodePlan, ...]
    sma_index: np.ndarray  # level slots of SMA wires
    sma_max_level: np.ndarray

    def value_slot(self, name: str) -> int:
        return self.values.index(name)


def plan(graph: Graph) -> Plan:
    """Index arrays for running ``graph``.

    Raises
    ------
    PlanError
        When a node reads a channel that no device provides, or writes one
        that is not an actuator, two nodes write the same actuator, or a
        node drives an SMA wire faster than the wire's ``min_period``.
    """
    inputs = [c for c in graph.channels if c.direction == "input"]
    outputs = [c for c in graph.channels if c.direction == "output"]
    virtual = [f"node:{n.name}" for n in graph.nodes] + [f"node:{a.name}" for a in graph.activities]
    values = tuple([c.name for c in inputs] + virtual)
    slot = {name: i for i, name in enumerate(values)}
    lo = np.array([c.range[0] for c in inputs] + [0.0] * len(virtual), dtype=float)
    hi = np.array([c.range[1] for c in inputs] + [1.0] * len(virtual), dtype=float)
    span = hi - lo
    if (span <= 0).any():
        bad = values[int(np.flatnonzero(span <= 0)[0])]
        raise PlanError(f"channel {bad!r} has an empty range; declare range (lo, hi) with lo < hi")
    levels = tuple(c.name for c in outputs)
    level_slot = {name: i for i, name in enumerate(levels)}
    device = {d.name: d for d in graph.devices}

    board_inputs: dict[str, list[str]] = {b.name: [] for b in graph.boards}
    board_outputs: dict[str, list[str]] = {b.name: [] for b in graph.boards}
    for c in graph.channels:
        side = board_inputs if c.direction == "input" else board_outputs
        side[device[c.device].board].append(c.name)
    boards = [
        BoardPlan(
            b.name,
            tuple(board_inputs[b.name]),
            np.array([slot[n] for n in board_inputs[b.name]], dtype=np.intp),
            tuple(board_outputs[b.name]),
            np.array([level_slot[n] for n in board_outputs[b.name]], dtype=np.intp),
        )
        for b in graph.boards
    ]

    writer: dict[str, str] = {}
    channel_device = {c.name: c.device for c in graph.channels}
    nodes = []
    for i, node in enumerate(graph.nodes):
        missing = [s for s in node.sensors if s not in slot]
        if missing:
            raise PlanError(f"node {node.name!r} reads {missing[0]!r}, which no device or node provides")
        if node.output not in level_slot:
            raise PlanError(f"node {node.name!r} writes {node.output!r}, which is not an actuator channel")
        if node.output in writer:
            raise PlanError(
                f"nodes {writer[node.output]!r} and {node.name!r} both write {node.output!r}; "
                "a channel has one writer"
            )
        writer[node.output] = node.name
        limits = device[channel_device[node.output]].sma
        if limits is not None and node.period < limits.min_period:
            raise PlanError(
                f"node {node.name!r} ticks every {node.period:g} s but drives SMA wire {node.output!r}, "
                f"whose shortest safe period is {limits.min_period:g} s; give the node a longer period"
            )
        nodes.append(
            NodePlan(
                node,
                i,
                np.array([slot[s] for s in node.sensors], dtype=np.intp),
                level_slot[node.output],
                slot[f"node:{node.name}"],
            )
        )

    smas = [(level_slot[c.name], device[c.device].sma) for c in outputs if device[c.device].kind == sma_wire.KIND.name]
    for i, limits in smas:
        if limits is None:
            raise PlanError(f"SMA wire {levels[i]!r} has no safety limits; declare its limits (max_level ...)")
    return Plan(
        graph=graph,
        values=values,
        value_lo=lo,
        value_span=span,
        levels=levels,
        boards=tuple(boards),
        nodes=tuple(nodes),
        sma_index=np.array([i for i, _ in smas], dtype=np.intp),
        sma_max_level=np.array([s.max_level for _, s in smas], dtype=float),
    )
