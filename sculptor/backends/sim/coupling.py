"""Sparse distance coupling between emitters and receivers (light, vibration).

Every receiver sees only emitters within a cutoff radius, so the coupling of
a board stays small however large the sculpture is; a k-d tree finds the
neighbours once at start.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def neighbour_coupling(
    receivers: np.ndarray,
    receiver_units: list[str],
    emitters: np.ndarray,
    emitter_units: list[str],
    fraction: float,
    half_distance: float,
    cutoff: float,
    tree: cKDTree | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Weights of nearby emitters for each receiver.

    The weight is 1 for an emitter of the receiver's own unit and
    ``fraction / (1 + (d / half_distance)**2)`` for any other emitter closer
    than ``cutoff`` (d in metres).

    Parameters
    ----------
    receivers, emitters : ndarray of shape (n, 3)
        Positions in metres.
    receiver_units, emitter_units : list of str
        Unit of each receiver and emitter.
    tree : cKDTree, optional
        A tree over ``emitters`` to reuse between boards.

    Returns
    -------
    index : ndarray of int
        Global indices of the emitters that matter to any receiver.
    weights : ndarray of shape (n_receivers, len(index))
    """
    if len(receivers) == 0 or len(emitters) == 0:
        return np.zeros(0, dtype=np.intp), np.zeros((len(receivers), 0))
    tree = tree if tree is not None else cKDTree(emitters)
    near = tree.query_ball_point(receivers, r=cutoff)
    index = np.array(sorted({j for js in near for j in js}), dtype=np.intp)
    column = {int(j): k for k, j in enumerate(index)}
    weights = np.zeros((len(receivers), len(index)))
    for i, js in enumerate(near):
        for j in js:
            if emitter_units[j] == receiver_units[i]:
                w = 1.0
            else:
                d = float(np.linalg.norm(receivers[i] - emitters[j]))
                w = fraction / (1.0 + (d / half_distance) ** 2)
            weights[i, column[j]] = w
    return index, weights
