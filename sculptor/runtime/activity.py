"""Cluster activity nodes at run time: count a cluster's big outputs (thesis 4.5.5).

The probability each activity node computes is written to its virtual
input ``node:<activity>``, where the prescribed engines of its cluster read
it for their random activations. Only those read it, so it is recounted
as often as the most frequent random activation checks (:meth:`period`),
not every I/O cycle.
"""

from __future__ import annotations

import numpy as np

from sculptor.prescribed import ClusterActivityNode
from sculptor.runtime.plan import Plan, PlanError


class Activities:
    """Every cluster activity node of a graph, updated from the current levels and outputs."""

    def __init__(self, plan: Plan, values: np.ndarray, levels: np.ndarray):
        self.values, self.levels, self.graph = values, levels, plan.graph
        value_slot = {name: i for i, name in enumerate(plan.values)}
        level_slot = {name: i for i, name in enumerate(plan.levels)}
        self.nodes = []
        for spec in plan.graph.activities:
            sources = []
            for name in spec.counted:
                key = name if name.startswith("node:") else f"node:{name}"
                if name in level_slot:
                    sources.append((name, levels, level_slot[name]))
                elif key in value_slot:
                    sources.append((name, values, value_slot[key]))
                else:
                    raise PlanError(
                        f"cluster activity {spec.name!r} counts {name!r}, which is neither an actuator channel nor a node"
                    )
            self.nodes.append((ClusterActivityNode(spec), sources, value_slot[f"node:{spec.name}"]))

    def period(self) -> float:
        """Seconds between recounts: the shortest ``every`` of any random activation (1 s if none)."""
        checks = [n.prescribed.random.every for n in self.graph.nodes
                  if n.prescribed is not None and n.prescribed.random is not None]
        return min(checks, default=1.0)

    def update(self) -> None:
        """Recount every cluster and write each probability to its virtual input."""
        for node, sources, slot in self.nodes:
            self.values[slot] = node.update({name: float(arr[i]) for name, arr, i in sources})
