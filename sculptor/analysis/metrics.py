"""The thesis' activation metrics (chapter 5, eq. 5.1-5.8) on binned output levels.

Every function takes ``levels``: an (N nodes, T bins) array of the nodes'
output levels averaged in each bin (:math:`\\bar m_{jt}`), NaN where a node
has no level yet. Nodes with NaN are left out of a bin's average.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

#: Intervals before the sample interval that belong to a sample (thesis 5.4.7: 30 s).
SAMPLE_SPAN = 30


def total_activation(levels: np.ndarray) -> np.ndarray:
    """Total activation :math:`a_t` per bin: the mean output of all nodes (eq. 5.1)."""
    return _nanmean(levels, axis=0)


def window_average(series: np.ndarray) -> float:
    """Average of a per-bin activation over the window's bins (eq. 5.2 and 5.4)."""
    return float(_nanmean(series, axis=0)) if len(series) else float("nan")


def cluster_activation(levels: np.ndarray, clusters: Sequence[str]) -> dict[str, np.ndarray]:
    """Cluster activation :math:`a_{ct}` per bin, eq. 5.1 restricted to each cluster (eq. 5.3)."""
    names = np.asarray(clusters)
    return {c: total_activation(levels[names == c]) for c in dict.fromkeys(clusters)}


def sample_window(levels: np.ndarray, index: int, span: int = SAMPLE_SPAN) -> np.ndarray:
    """The bins ``index - span .. index`` (inclusive) that belong to a sample point."""
    if index < span or index >= levels.shape[1]:
        raise ValueError(f"the sample interval {index} needs bins {index - span}..{index}, "
                         f"but only 0..{levels.shape[1] - 1} are available")
    return levels[:, index - span : index + 1]


def sample_average(window: np.ndarray, weights: np.ndarray | None = None) -> float:
    """Average sample average activation (eq. 5.5); with ``weights = 1/d_j`` the proximal form (eq. 5.7).

    Each node's mean over the sample's 31 intervals, (weighted,) averaged over nodes.
    """
    return _over_nodes(_nanmean(window, axis=1), weights)


def sample_peak(window: np.ndarray, weights: np.ndarray | None = None) -> float:
    """Average sample peak activation (eq. 5.6); with ``weights = 1/d_j`` the proximal form (eq. 5.8)."""
    with warnings.catch_warnings():  # a node with no level in the window: NaN, left out
        warnings.simplefilter("ignore", RuntimeWarning)
        peaks = np.nanmax(window, axis=1)
    return _over_nodes(peaks, weights)


def inverse_distances(positions: np.ndarray, visitor: Sequence[float]) -> np.ndarray:
    """:math:`1/d_j` for each node position (rows of ``positions``) from the visitor (eq. 5.7, 5.8)."""
    d = np.linalg.norm(positions - np.asarray(visitor, dtype=float), axis=1)
    if np.any(d == 0):
        raise ValueError("the visitor stands exactly at a node's position; the proximal metrics divide by that distance")
    return 1.0 / d


def pearson(x: Sequence[float], y: Sequence[float]) -> tuple[float, float]:
    """Pearson's r between a metric and the ratings, with its two-sided p-value."""
    from scipy import stats

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan"), float("nan")
    r, p = stats.pearsonr(x, y)
    return float(r), float(p)


def _over_nodes(per_node: np.ndarray, weights: np.ndarray | None) -> float:
    keep = ~np.isnan(per_node)
    if not keep.any():
        return float("nan")
    values = per_node[keep] if weights is None else per_node[keep] * weights[keep]
    return float(values.mean())


def _nanmean(a: np.ndarray, axis: int) -> np.ndarray:
    count = np.sum(~np.isnan(a), axis=axis)
    total = np.nansum(a, axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)
