"""What a session remembers about how it was started."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any


@dataclass
class SessionInfo:
    """The run's configuration, written to the ``sessions`` row.

    Attributes
    ----------
    source : str or None
        The ``.sculpt`` source text (its sha256 is stored beside it).
    graph : str, mapping or object with ``to_json()``, or None
        The compiled runtime graph; stored as JSON text.
    seed, scenario, links, profile, backend
        As chosen on the command line.
    clusters : mapping of node name to cluster name
        Overrides the cluster the recorder would otherwise read from the graph
        (or, failing that, the node name's first dotted part).
    extra : dict
        Anything else JSON-able worth keeping with the session.
    """

    source: str | None = None
    graph: Any = None
    seed: int | None = None
    scenario: str | None = None
    links: str | None = None
    profile: str | None = None
    backend: str | None = None
    clusters: Mapping[str, str] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    def graph_json(self) -> str | None:
        """The graph as JSON text, whatever form it was given in."""
        if self.graph is None or isinstance(self.graph, str):
            return self.graph
        if hasattr(self.graph, "to_json"):
            return self.graph.to_json()
        return json.dumps(self.graph, sort_keys=True)

    def source_hash(self) -> str | None:
        """sha256 of the source text, so identical sculptures can be grouped."""
        return None if self.source is None else hashlib.sha256(self.source.encode()).hexdigest()
