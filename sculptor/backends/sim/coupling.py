"""Sparse distance coupling between emitters and receivers (light, vibration).

Every receiver sees only emitters within a cutoff radius, so the coupling of
a board stays small however large the sculpture is; a k-d tree finds the
neighbours once at start.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_array
from scipy.spatial import cKDTree


def neighbour_coupling(
    receivers: np.ndarray,
    receiver_units: np.ndarray,
    emitters: np.ndarray,
    emitter_units: np.ndarray,
    fraction: float,
    half_distance: float,
    cutoff: float,
    tree: cKDTree | None = None,
) -> csr_array:
    """Weights of nearby emitters for each receiver, as a sparse matrix.

    The weight is 1 for an emitter of the receiver's own unit and
    ``fraction / (1 + (d / half_distance)**2)`` for any other emitter closer
    than ``cutoff`` (d in metres).

    Parameters
    ----------
    receivers, emitters : ndarray of shape (n, 3)
        Positions in metres.
    receiver_units, emitter_units : ndarray of str
        Unit of each receiver and emitter.
    tree : cKDTree, optional
        A tree over ``emitters`` to reuse between boards.

    Returns
    -------
    scipy.sparse.csr_array of shape (n_receivers, n_emitters)
    """
    shape = (len(receivers), len(emitters))
    if len(receivers) == 0 or len(emitters) == 0:
        return csr_array(shape)
    tree = tree if tree is not None else cKDTree(emitters)
    near = tree.query_ball_point(receivers, r=cutoff)
    rows = np.repeat(np.arange(len(receivers)), [len(js) for js in near])
    cols = np.array([j for js in near for j in js], dtype=np.intp)
    d = np.linalg.norm(receivers[rows] - emitters[cols], axis=1)
    same = receiver_units[rows] == emitter_units[cols]
    weights = np.where(same, 1.0, fraction / (1.0 + (d / half_distance) ** 2))
    return csr_array((weights, (rows, cols)), shape=shape)
