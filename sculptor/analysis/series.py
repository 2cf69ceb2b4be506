"""Per-node time series of tick fields, engine snapshots and events, for the thesis' figures (5.1-5.8)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from sculptor.analysis.errors import AnalysisError
from sculptor.record.reader import LogReader

if TYPE_CHECKING:
    from sculptor.cbla import CBLAEngine

#: Tick columns a series may ask for (all numeric).
NUMERIC = ("time", "output", "best_action", "error", "region", "regions", "action_value", "epsilon",
           "explored", "relative_action_value", "m_max", "idle")


def learning_node(log: LogReader, session: int, node: str | None) -> str:
    """``node`` checked against the session, or the first node that ran the CBLA engine."""
    names = {nid: name for name, (nid, _) in log.nodes().items()}
    if node is not None:
        if node not in names.values():
            known = sorted(names.values())
            raise AnalysisError(f"session {session} has no node {node!r}; known nodes: {', '.join(known[:8])}"
                                + (" ..." if len(known) > 8 else ""))
        return node
    row = log.query("SELECT node FROM ticks WHERE session = ? AND region IS NOT NULL LIMIT 1", (session,))
    if not row:
        raise AnalysisError(f"session {session} has no CBLA ticks: its nodes ran prescribed rules, so this figure"
                            " has no learner to show (--kind activation draws any session)")
    return names[row[0][0]]


def node_series(log: LogReader, session: int, node: str, columns: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Columns of one node's ticks in time order, NULL as NaN."""
    bad = [c for c in columns if c not in NUMERIC]
    if bad:
        raise ValueError(f"not a numeric tick column: {bad[0]}")
    nid = log.nodes()[node][0]
    rows = log.query(f"SELECT {', '.join(columns)} FROM ticks WHERE session = ? AND node = ? ORDER BY time, rowid",
                     (session, nid))
    data = np.array(rows, dtype=float).reshape(len(rows), len(columns))
    return {c: data[:, i] for i, c in enumerate(columns)}


def latest_engine(log: LogReader, session: int, node: str) -> tuple[CBLAEngine, float] | None:
    """The CBLA engine of ``node``'s latest snapshot in ``session`` and the snapshot's time, or None without one."""
    from sculptor.cbla import CBLAEngine

    snap = log.latest_snapshots(session, node).get(node)
    if snap is None:
        return None
    try:
        return CBLAEngine.from_state(snap.meta, snap.arrays), snap.time
    except (ValueError, KeyError) as exc:
        raise AnalysisError(f"the snapshot of node {node} cannot be loaded by this sculptor ({exc})") from None


def final_regions(log: LogReader, session: int, node: str) -> list[int] | None:
    """Ids of the regions ``node`` had at its latest snapshot (the regions Fig. 5.1 draws), or None without one.

    The other regions of its ticks were split or merged away before it.
    """
    found = latest_engine(log, session, node)
    return None if found is None else [r.id for r in found[0].regions()]


@dataclass(frozen=True)
class Mark:
    """One row of the ``events`` table: an engine switch, a scenario trigger, a board's event ..."""

    time: float
    kind: str
    source: str | None
    data: dict[str, Any] = field(default_factory=dict)


def run_time(log: LogReader, session: int) -> float | None:
    """The run time of the session's last tick (None before its first): how far its figures reach."""
    return log.query("SELECT max(time) FROM ticks WHERE session = ?", (session,))[0][0]


def events(log: LogReader, session: int) -> list[Mark]:
    """The session's events in time order, but its ``cone`` events: a visitor's walk is shaded already, and a
    cone event per sensor passed would bury the figure's other marks (they serve the latency measure)."""
    rows = log.query("SELECT time, kind, source, data FROM events WHERE session = ? AND kind != 'cone' "
                     "ORDER BY time, rowid", (session,))
    return [Mark(t, kind, source, json.loads(data or "{}")) for t, kind, source, data in rows]
