"""One region of sensorimotor space and its expert (thesis 3.1.3).

A region owns its exemplars in a fixed-size ring (oldest dropped), the
sufficient statistics of its linear model kept in step with the ring, its
own model coefficients (one model per region: the original shared one model
object between all regions, a defect), its KGA, and its split bookkeeping.
Internal regions of the tree keep only their bounds and cut.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg.blas import dger

from sculptor.cbla.kga import KGA


@dataclass
class Region:
    """A node of the region tree; a leaf when `left` is None."""

    id: int
    parent: int | None
    depth: int
    lo: np.ndarray                # lower bounds in SM space (inclusive)
    hi: np.ndarray                # upper bounds in SM space (exclusive)
    split_threshold: float        # tau1 of this region (eq. 3.3)
    quality_threshold: float      # split quality a split of this region must reach
    quality_decay: float          # the decay of this region's level: its children's threshold is quality x this
    kga: KGA
    capacity: int
    n_sensors: int
    lock: int = 0                 # appends left before a split may be tried again
    left: int | None = None
    right: int | None = None
    cut_dim: int = -1
    cut_value: float = 0.0
    count: int = 0
    head: int = 0                 # ring slot the next exemplar goes to
    Z: np.ndarray = field(default=None, repr=False)   # ring of exemplars [SM(t), 1, S(t+1)]
    T: np.ndarray = field(default=None, repr=False)   # tick of each exemplar
    M: np.ndarray = field(default=None, repr=False)   # Z^T Z: holds G = X1^T X1 and B = X1^T Y
    W: np.ndarray = field(default=None, repr=False)   # coefficients, intercept last row
    WT: list = field(default=None, repr=False)        # W transposed as lists, kept equal to W
    estimator: object = field(default=None, repr=False)  # a refit-based scikit-learn model
    appends: int = 0              # exemplars added since the statistics were last rebuilt
    sparse: list | None = field(default=None, repr=False, compare=False)
    # When every coefficient of W is zero: the intercepts (W's last row) as a list, which
    # is then the whole prediction; None: not known. Derived from W, not saved.

    def __post_init__(self) -> None:
        d = len(self.lo)
        if self.Z is None:
            q = d + 1 + self.n_sensors
            self.Z = np.zeros((self.capacity, q))
            self.T = np.zeros(self.capacity, dtype=np.int64)
            self.M = np.zeros((q, q))
            self.W = np.zeros((d + 1, self.n_sensors))
        self.WT = self.W.T.tolist()  # per output: coefficients then intercept, for scalar work

    @property
    def is_leaf(self) -> bool:
        return self.left is None

    def add(self, z, tick: int) -> None:
        """Add exemplar z = [SM(t), 1, S(t+1)] (an array or a list), dropping the oldest when
        full; keep M in step.

        The statistics are rebuilt from the ring every `capacity` appends, so
        rounding from the add/remove updates cannot accumulate over months.
        The rank-1 updates are BLAS ``dger`` calls on the transposed (Fortran-
        ordered) view of the symmetric M, in place: less than half the cost of
        forming an outer product and adding it.
        """
        h = self.head
        MT = self.M.T
        row = self.Z[h]
        if self.count == self.capacity:
            dger(-1.0, row, row, 1, 1, MT, 1, 1, 1)  # positional: half the call cost of keywords
        else:
            self.count += 1
        row[:] = z
        self.T[h] = tick
        self.head = h + 1 if h + 1 < self.capacity else 0
        self.appends += 1
        if self.appends >= self.capacity:
            self.rebuild_stats()
        else:
            dger(1.0, row, row, 1, 1, MT, 1, 1, 1)  # (alpha, x, y, incx, incy, a, overwrite_x, _y, _a)

    def exemplars(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(SM, S(t+1), tick) of the exemplars, oldest first (copies)."""
        if self.count < self.capacity:
            idx = np.arange(self.count)
        else:
            idx = (np.arange(self.capacity) + self.head) % self.capacity
        d = len(self.lo)
        Z = self.Z[idx]
        return Z[:, :d], Z[:, d + 1:], self.T[idx]

    def fill(self, X: np.ndarray, Y: np.ndarray, T: np.ndarray) -> None:
        """Replace the exemplars by (X, Y, T), oldest first, keeping the newest `capacity`."""
        X, Y, T = X[-self.capacity:], Y[-self.capacity:], T[-self.capacity:]
        n = len(X)
        d = len(self.lo)
        self.Z[:n, :d] = X
        self.Z[:n, d] = 1.0
        self.Z[:n, d + 1:] = Y
        self.T[:n] = T
        self.count = n
        self.head = n % self.capacity
        self.rebuild_stats()

    def rebuild_stats(self) -> None:
        """Recompute M = Z^T Z from the exemplars."""
        Z = self.Z[:self.count]
        self.M[...] = Z.T @ Z
        self.appends = 0

    def release(self) -> None:
        """Drop the exemplar storage of a region that became internal."""
        self.Z = self.T = self.M = self.W = np.zeros((0, 0))
        self.WT = []
        self.sparse = None
        self.estimator = None
        self.count = self.head = self.appends = 0

    def to_state(self) -> tuple[dict, dict[str, np.ndarray]]:
        """Plain data: the scalars as a JSON-able dict, the arrays by name."""
        meta = {
            "id": self.id, "parent": self.parent, "depth": self.depth,
            "split_threshold": self.split_threshold, "quality_threshold": self.quality_threshold,
            "quality_decay": self.quality_decay,
            "kga": self.kga.to_state(), "lock": self.lock, "left": self.left, "right": self.right,
            "cut_dim": self.cut_dim, "cut_value": self.cut_value, "count": self.count,
            "head": self.head, "appends": self.appends,
        }
        arrays = {"lo": self.lo, "hi": self.hi}
        if self.is_leaf:
            arrays.update(Z=self.Z, T=self.T, M=self.M, W=self.W)
        return meta, arrays

    @classmethod
    def from_state(cls, meta: dict, arrays: dict[str, np.ndarray], kga: KGA,
                   capacity: int, n_sensors: int) -> Region:
        leaf = meta["left"] is None
        region = cls(
            id=int(meta["id"]), parent=meta["parent"], depth=int(meta["depth"]),
            lo=np.array(arrays["lo"], dtype=float), hi=np.array(arrays["hi"], dtype=float),
            split_threshold=float(meta["split_threshold"]),
            quality_threshold=float(meta["quality_threshold"]), quality_decay=float(meta["quality_decay"]), kga=kga,
            capacity=capacity, n_sensors=n_sensors, lock=int(meta["lock"]),
            left=meta["left"], right=meta["right"], cut_dim=int(meta["cut_dim"]),
            cut_value=float(meta["cut_value"]), count=int(meta["count"]),
            head=int(meta["head"]), appends=int(meta["appends"]),
            **({k: np.array(arrays[k]) for k in ("Z", "T", "M", "W")} if leaf else {}),
        )
        if not leaf:
            region.release()
        return region
