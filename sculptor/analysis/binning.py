"""Output levels averaged in time bins, read from a log with SQL and numpy.

Bins are aligned to multiples of the bin width from run time 0, so "the
interval containing a sample point" (thesis 5.4.7) is ``floor(t / width)``.
A node that did not tick in a bin keeps the level of its previous tick
(its actuator holds it), looking back at most :data:`LOOKBACK` seconds before
the window; before a node's first tick its level is NaN, and a node with no
level anywhere in the window is left out.
"""

from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass

import numpy as np

from sculptor.analysis.errors import AnalysisError
from sculptor.record.reader import LogReader

#: Seconds before a window searched for each node's held level.
LOOKBACK = 60.0


@dataclass
class Binned:
    """Binned output levels of a session.

    Attributes
    ----------
    nodes, clusters : list of str
        Row order of ``levels`` and each row's cluster.
    first : int
        Index of the first bin (its start time is ``first * width``).
    width : float
        Bin width in seconds.
    levels : ndarray, shape (n_nodes, n_bins)
        Mean output level per node and bin, held forward; NaN before a node's first tick.
    """

    nodes: list[str]
    clusters: list[str]
    first: int
    width: float
    levels: np.ndarray

    def times(self) -> np.ndarray:
        """Start time of each bin."""
        return (self.first + np.arange(self.levels.shape[1])) * self.width

    def index(self, t: float) -> int:
        """Column of the bin that contains time ``t``."""
        return math.floor(t / self.width) - self.first


def session_span(log: LogReader, session: int, width: float) -> tuple[float, float]:
    """Run times a session covers: from the start of the bin of its first tick to the end of the bin of its last.

    Past the last tick nothing can honestly be held forward, so the analysis
    keeps windows and sample points inside this span.
    """
    if width <= 0:
        raise AnalysisError(f"the bin width must be positive, not {width:g} s; give e.g. --bin 1s")
    (first, last), = log.query("SELECT min(time), max(time) FROM ticks WHERE session = ?", (session,))
    if first is None:
        raise AnalysisError(f"session {session} has no ticks; choose another --session")
    return math.floor(first / width + 1e-9) * width, (math.floor(last / width + 1e-9) + 1) * width


def binned_levels(log: LogReader, session: int, start: float, end: float, width: float,
                  select: str | None = None) -> Binned:
    """Bin the outputs of ``session`` over bins starting in [start, end).

    ``select`` is a glob over node names (e.g. ``"*.light*"``) to keep a subset.
    """
    if width <= 0:
        raise AnalysisError(f"the bin width must be positive, not {width:g} s; give e.g. --bin 1s")
    first = math.ceil(start / width - 1e-9)
    n_bins = max(0, math.ceil(end / width - 1e-9) - first)
    every = log.nodes()
    nodes = {name: info for name, info in every.items() if select is None or fnmatch.fnmatchcase(name, select)}
    lo, hi = first * width, (first + n_bins) * width
    node_of, time_of, output_of = log.outputs(session, lo, hi)
    names = list(nodes)
    row_of = np.full(max([nid for nid, _ in every.values()], default=0) + 1, -1)
    for row, name in enumerate(names):
        row_of[nodes[name][0]] = row
    rows = row_of[node_of]
    keep = rows >= 0
    cols = np.clip(np.floor(time_of[keep] / width).astype(np.int64) - first, 0, max(n_bins - 1, 0))
    flat = rows[keep] * n_bins + cols  # clip: guards float rounding at the edges
    size = len(names) * n_bins
    sums = np.bincount(flat, weights=output_of[keep], minlength=size)
    counts = np.bincount(flat, minlength=size)
    with np.errstate(invalid="ignore"):
        levels = (sums / counts).reshape(len(names), n_bins)
    levels = _hold(levels, _levels_before(log, session, lo, nodes, names))
    present = ~np.isnan(levels).all(axis=1) if n_bins else np.zeros(len(names), bool)
    kept = [n for n, p in zip(names, present) if p]
    return Binned(kept, [nodes[n][1] or n.split(".", 1)[0] for n in kept], first, width, levels[present])


def _levels_before(log: LogReader, session: int, lo: float, nodes: dict, names: list[str]) -> np.ndarray:
    """Each node's last output in the LOOKBACK seconds before ``lo`` (NaN if none)."""
    last = dict(log.query(
        "SELECT node, output FROM (SELECT node, output, max(time) FROM ticks"
        " WHERE session = ? AND time >= ? AND time < ? AND output IS NOT NULL GROUP BY node)",
        (session, lo - LOOKBACK, lo)))
    return np.array([last.get(nodes[n][0], np.nan) for n in names], dtype=float)


def _hold(levels: np.ndarray, before: np.ndarray) -> np.ndarray:
    """Fill empty bins with the node's previous level (zero-order hold)."""
    filled = np.concatenate([before[:, None], levels], axis=1)
    n_rows, n_cols = filled.shape
    idx = np.where(np.isnan(filled), 0, np.arange(n_cols))
    np.maximum.accumulate(idx, axis=1, out=idx)
    filled = filled[np.arange(n_rows)[:, None], idx]
    return filled[:, 1:]
