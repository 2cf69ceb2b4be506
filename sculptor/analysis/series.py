"""Per-node time series of tick fields, for the thesis' per-node figures (5.2-5.6)."""

from __future__ import annotations

import numpy as np

from sculptor.analysis.errors import AnalysisError
from sculptor.record.reader import LogReader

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


def trigger_times(log: LogReader, session: int, start: float, end: float) -> list[float]:
    """Times of the ``trigger`` events in [start, end]."""
    return [t for t, in log.query("SELECT time FROM events WHERE session = ? AND kind = 'trigger'"
                                  " AND time BETWEEN ? AND ? ORDER BY time", (session, start, end))]
