"""Region splitter: relative variance (eq. 3.5) and the divide-and-zoom-in cut search.

Variances are measured on the leading principal component of the labels
S(t+1) (thesis 3.1.5). Sorting the exemplars once along a dimension and
keeping prefix sums makes every candidate cut an O(1) evaluation; the
search picks its cut and counts its evaluations exactly as the thesis
describes (it does not take the global minimum), while costing little.
:func:`random_cut` is the Feb-2015 engine's cut instead (``cut_search = random``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Cut:
    """The best cut found: SM dimension, cut value, relative variance, evaluations used."""

    dim: int
    value: float
    relative_variance: float
    evaluations: int

    @property
    def quality(self) -> float:
        """Split quality 1 - S_relative: 0 when the cut does not lower the variance."""
        return 1.0 - self.relative_variance


def principal_labels(Y: np.ndarray) -> np.ndarray:
    """Project the labels onto their leading principal component.

    All principal components together hold exactly the total variance of Y
    (a rotation keeps the trace), so the thesis' emphasis on "the direction
    of maximum variance" is taken literally: the leading component only.
    """
    Yc = Y - Y.mean(axis=0)
    if Y.shape[1] == 1:
        return Yc[:, 0]
    _, vecs = np.linalg.eigh(Yc.T @ Yc)
    return Yc @ vecs[:, -1]


class SortedDimension:
    """Exemplars sorted along one SM dimension, with prefix sums of z and z^2.

    ``relative_variance(i)`` is eq. 3.5 for the cut between sorted positions
    i and i+1, with S_1, S_2 the children's within-group sums of squares and
    S_{1,2} the parent's, so 1 means no improvement and 0 a perfect cut.
    """

    def __init__(self, x: np.ndarray, z: np.ndarray, min_child: int) -> None:
        order = np.argsort(x)  # ties are never cut, so their order does not matter
        self.x = x[order]
        zs = z[order]
        self.s1 = np.cumsum(zs)
        self.s2 = np.cumsum(zs * zs)
        n = len(x)
        self.n = n
        self.total = self.s2[-1] - self.s1[-1] ** 2 / n
        pos = np.arange(min_child - 1, n - min_child)
        #: cut positions that separate distinct values and leave both children big enough
        self.positions = pos[self.x[pos] < self.x[pos + 1]] if len(pos) else pos

    def relative_variance(self, i: np.ndarray) -> np.ndarray:
        """Eq. 3.5 for the cuts after sorted positions `i` (an integer array)."""
        n_l = i + 1
        n_r = self.n - n_l
        s1, s2 = self.s1, self.s2
        sse_l = s2[i] - s1[i] ** 2 / n_l
        sse_r = (s2[-1] - s2[i]) - (s1[-1] - s1[i]) ** 2 / n_r
        if self.total <= 0.0:
            return np.ones(len(i))
        return (sse_l + sse_r) / self.total

    def cut_value(self, i: int) -> float:
        return float(0.5 * (self.x[i] + self.x[i + 1]))


def divide_and_zoom(n: int, evaluate: Callable[[np.ndarray], np.ndarray], k: int,
                    rounds: int) -> tuple[int, float, int]:
    """Search n ordered candidate cuts for a low value (thesis 3.1.5, Figure 3.6).

    Evaluates the first, the last and k evenly spaced candidates between;
    zooms into the range between the best one's evaluated neighbours; repeats
    while more than k candidates remain (at most `rounds` zooms); finally
    evaluates every candidate left in the range. `evaluate` maps an array of
    candidate indices to their values. Returns (best index, its value, number
    of distinct candidates evaluated). The result is a local minimum of the
    final range, which is bounded by evaluated points that are no better.
    """
    seen: set[int] = set()
    lo, hi = 0, n - 1
    for _ in range(rounds):
        if hi - lo + 1 <= k:
            break
        probe = np.array(sorted({lo + ((hi - lo) * i + (k + 1) // 2) // (k + 1) for i in range(k + 2)}))
        values = evaluate(probe)
        seen.update(probe.tolist())
        b = int(values.argmin())
        lo = int(probe[max(b - 1, 0)])
        hi = int(probe[min(b + 1, len(probe) - 1)])
    final = np.arange(lo, hi + 1)
    values = evaluate(final)
    seen.update(final.tolist())
    b = int(values.argmin())
    return int(final[b]), float(values[b]), len(seen)


def find_cut(X: np.ndarray, Y: np.ndarray, k: int, rounds: int, min_child: int) -> Cut | None:
    """Best cut over every SM dimension by divide-and-zoom, or None when no cut is allowed.

    A cut must leave at least `min_child` exemplars on each side.
    """
    z = principal_labels(Y)
    best: Cut | None = None
    evaluations = 0
    for dim in range(X.shape[1]):
        sd = SortedDimension(X[:, dim], z, min_child)
        if len(sd.positions) == 0:
            continue
        pos = sd.positions
        # With prefix sums every cut costs O(1): one vectorised pass over all of them is
        # cheaper than picking them out one by one, and divide-and-zoom reads from it.
        rel_all = sd.relative_variance(pos)
        i, rel, used = divide_and_zoom(len(pos), rel_all.__getitem__, k, rounds)
        evaluations += used
        if best is None or rel < best.relative_variance:
            best = Cut(dim, sd.cut_value(int(pos[i])), rel, 0)
    if best is None:
        return None
    return Cut(best.dim, best.value, best.relative_variance, evaluations)


#: The floor of a group's mean square label in :func:`random_cut`: one 12-bit count squared, in the
#: normalised units the engine sees (the 2015 engine, in counts, floored it at 1, RegionSplitter.py:154).
MEAN_SQUARE_FLOOR = (1.0 / 4095.0) ** 2
#: Random cut values tried per SM dimension, and the grid over the exemplars' span they are drawn from.
RANDOM_CUTS, RANDOM_GRID = 50, 100


def normalised_variance(Y: np.ndarray) -> float:
    """The 2015 engine's score of one group of labels: its size times the mean, over label
    dimensions, of the squared deviations from the mean summed and divided by the mean square
    (floored at :data:`MEAN_SQUARE_FLOOR`)."""
    ms = np.maximum(np.mean(Y * Y, axis=0), MEAN_SQUARE_FLOOR)
    return len(Y) * float(np.mean(np.sum((Y - Y.mean(axis=0)) ** 2, axis=0) / ms))


def random_cut(X: np.ndarray, Y: np.ndarray, min_child: int, rng: np.random.Generator) -> Cut | None:
    """The cut of the Feb-2015 engine (Oudeyer's; RegionSplitter.py:116-176 at f0feabc of the original).

    Per SM dimension, RANDOM_CUTS values drawn at random from RANDOM_GRID evenly
    spaced points over the exemplars' span; each splits the exemplars into
    x <= value and x > value and is scored by the sum of both groups'
    :func:`normalised_variance`; the lowest score over every dimension wins
    (ties: the first found). A cut that leaves a side fewer than
    `min_child` exemplars is skipped (the original skipped only empty sides;
    sculptor's regions need enough exemplars for their linear model). The
    returned cut's relative variance is eq. 3.5's for that cut, so
    `split_quality` applies as with the divide-and-zoom search.
    """
    best = None
    for dim in range(X.shape[1]):
        x = X[:, dim]
        grid = np.linspace(x.min(), x.max(), RANDOM_GRID)
        for value in grid[rng.integers(RANDOM_GRID, size=RANDOM_CUTS)]:
            left = x <= value
            n_left = int(left.sum())
            if n_left < min_child or len(x) - n_left < min_child:
                continue
            score = normalised_variance(Y[left]) + normalised_variance(Y[~left])
            if best is None or score < best[0]:
                best = (score, dim, float(value), left)
    if best is None:
        return None
    _, dim, value, left = best
    z = principal_labels(Y)
    total = float(np.sum((z - z.mean()) ** 2))
    within = sum(float(np.sum((g - g.mean()) ** 2)) for g in (z[left], z[~left]))
    # the engine's regions hold x < cut on the left: the next float above the value keeps x <= value there
    return Cut(dim, float(np.nextafter(value, np.inf)), within / total if total > 0.0 else 1.0, 2 * RANDOM_CUTS)
