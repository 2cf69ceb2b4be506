"""The region tree of one node: a binary partition of SM space whose leaves are the experts.

It owns the regions, finds the leaf of any SM point (all candidates at
once), splits a region (criteria 3.3-3.4, cut by divide-and-zoom, retract
and lock), and merges sibling leaves whose experts became equivalent or to
stay under the region cap (sculptor's answer to thesis 6.1).
"""

from __future__ import annotations

import math

import numpy as np

from sculptor.cbla.kga import KGA, ValueRule
from sculptor.cbla.models import LASSO_FULL_EVERY
from sculptor.cbla.region import Region
from sculptor.cbla.split import find_cut, random_cut


class RegionTree:
    """Regions by id (the root is 0), the leaves' action values, split and merge counters."""

    def __init__(self, p: dict, model, n_sensors: int, n_actions: int, rng: np.random.Generator | None = None) -> None:
        self.p = p
        self.rng = rng if rng is not None else np.random.default_rng()  # the engine's: `cut_search = random` draws
        self.model = model
        self.n_sensors = n_sensors
        self.n_actions = n_actions
        self.d = n_sensors + n_actions
        self.min_child = self.d + 1  # enough exemplars to determine a linear model with intercept
        self.next_id = 1
        self.splits = 0
        self.merges = 0
        self.uses_stats = model.uses_stats
        self.mean_error_threshold = p["mean_error_threshold"]
        self.rule = ValueRule.from_params(p)
        root = self.new_region(0, None, 0, np.full(self.d, -np.inf), np.full(self.d, np.inf),
                               p["split_threshold"], p["split_quality"], p["split_quality_decay"], KGA(self.rule))
        self.regions: dict[int, Region] = {0: root}
        self.rebuild_leaves()

    def new_region(self, rid, parent, depth, lo, hi, tau1, quality, decay, kga) -> Region:
        return Region(id=rid, parent=parent, depth=depth, lo=lo, hi=hi, split_threshold=float(tau1),
                      quality_threshold=float(quality), quality_decay=float(decay), kga=kga,
                      capacity=self.p["max_exemplars"], n_sensors=self.n_sensors)

    def child_decay(self, region: Region) -> float:
        """The quality decay of `region`'s children's level: d (2 - d) compounding (the 2016 original,
        cbla_expert.py:212), or d again (constant)."""
        d = region.quality_decay
        return d * (2.0 - d) if self.p["quality_decay_rule"] == "compounding" else d

    def set_value(self, region: Region, q: float) -> None:
        """Record the leaf's new action value q in the flat array candidates are scored from."""
        pos = self.leaf_pos[region.id]
        self.leaf_q[pos] = q
        self.leaf_ql[pos] = q

    def maybe_split(self, region: Region, mean_error: float) -> None:
        """Split `region` if it is not locked and meets criteria 1 (eq. 3.3) and 2 (eq. 3.4).

        `mean_error` is the region's <e(t+1)>, just computed by its KGA.
        """
        if region.lock > 0:
            region.lock -= 1
        elif region.count > region.split_threshold and mean_error > self.mean_error_threshold:  # eq. 3.3, 3.4
            self._try_split(region)

    def fit(self, region: Region, track: bool = False) -> None:
        """Update the region's own model after its exemplars changed.

        `track` (the per-tick update after one new exemplar) lets the model
        follow its optimum cheaply, converging every `LASSO_FULL_EVERY` appends;
        otherwise (new and merged regions) it converges.
        """
        if self.model.uses_stats:
            if track and region.appends % LASSO_FULL_EVERY:
                region.sparse = self.model.update(region.M, region.count, region.W, region.WT, region.sparse)
            else:
                res = self.model.fit(region.M, region.count, region.W)
                if res is not None:  # Lasso hands back W's lists and whether it is all zero
                    region.WT, region.sparse = res
                else:
                    d = self.d
                    region.WT = WT = region.W.T.tolist()
                    region.sparse = None if any([any(w[:d]) for w in WT]) else [w[d] for w in WT]
        else:
            X, Y, _ = region.exemplars()
            region.estimator = self.model.refit(X, Y)

    def predict(self, region: Region, x1: list[float]) -> np.ndarray:
        """S' predicted by the region's expert for x1 = [S, M, 1] (eq. 3.2)."""
        if self.model.uses_stats:
            return np.dot(x1, region.W)
        return self.model.predict(region.estimator, np.array(x1[:-1]), self.n_sensors)

    def _try_split(self, region: Region) -> None:
        """Cut the region in two (Figure 3.4), or retract and lock when the cut is not good
        enough or no room can be made under the region cap."""
        p = self.p
        X, Y, T = region.exemplars()
        if p["cut_search"] == "random":  # the 2015 engine's
            cut = random_cut(X, Y, self.min_child, self.rng)
        else:
            cut = find_cut(X, Y, p["zoom_candidates"], p["zoom_rounds"], self.min_child)
        if (cut is None or cut.quality < region.quality_threshold  # retract, wait before retrying
                or (len(self.leaf_ids) >= p["max_regions"] and not self._merge_closest(exclude=region.id))):
            region.lock = p["split_lock_count"]
            return
        left_mask = X[:, cut.dim] < cut.value
        children = []
        keep_value = p["child_value"] == "inherit"
        for mask, side in ((left_mask, "left"), (~left_mask, "right")):
            lo, hi = region.lo.copy(), region.hi.copy()
            if side == "left":
                hi[cut.dim] = cut.value
            else:
                lo[cut.dim] = cut.value
            child = self.new_region(self.next_id, region.id, region.depth + 1, lo, hi,
                                     region.split_threshold * p["split_threshold_growth"],
                                     cut.quality * region.quality_decay, self.child_decay(region),
                                     region.kga.copy(keep_value))
            self.next_id += 1
            child.fill(X[mask], Y[mask], T[mask])
            child.W[...] = region.W  # warm start
            self.fit(child)
            self.regions[child.id] = child
            children.append(child.id)
        region.left, region.right = children
        region.cut_dim, region.cut_value = cut.dim, cut.value
        region.release()
        self.splits += 1
        self.rebuild_leaves()

    def _model_distance(self, a: Region, b: Region) -> float:
        """How different two sibling experts are: the larger of the RMS gap of their
        predictions over both regions' exemplars and the gap of their mean errors."""
        Xa, _, _ = a.exemplars()
        Xb, _, _ = b.exemplars()
        X1 = np.ones((len(Xa) + len(Xb), self.d + 1))
        X1[:, :-1] = np.concatenate([Xa, Xb])
        if self.model.uses_stats:
            gap = X1 @ (a.W - b.W)
        else:
            rows = X1.tolist()
            gap = np.array([self.predict(a, x) for x in rows]) - np.array([self.predict(b, x) for x in rows])
        return max(math.sqrt(float(np.mean(gap * gap))), abs(a.kga.mean_error - b.kga.mean_error))

    def _sibling_pairs(self) -> list[Region]:
        """Internal regions whose two children are both leaves."""
        return [r for r in self.regions.values()
                if not r.is_leaf and self.regions[r.left].is_leaf and self.regions[r.right].is_leaf]

    def merge_equivalent(self) -> None:
        """Merge every pair of sibling leaves whose experts became equivalent."""
        tol = self.p["merge_tolerance"]
        for parent in self._sibling_pairs():
            a, b = self.regions[parent.left], self.regions[parent.right]
            if a.count >= self.min_child and b.count >= self.min_child and self._model_distance(a, b) < tol:
                self._merge(parent)

    def _merge_closest(self, exclude: int) -> bool:
        """Merge the most similar pair of sibling leaves (not `exclude`) to make room; False if none."""
        best, best_d = None, math.inf
        for parent in self._sibling_pairs():
            if exclude in (parent.left, parent.right):
                continue
            dist = self._model_distance(self.regions[parent.left], self.regions[parent.right])
            if dist < best_d:
                best, best_d = parent, dist
        if best is None:
            return False
        self._merge(best)
        return True

    def _merge(self, parent: Region) -> None:
        """Fold two sibling leaves back into their parent, which becomes a leaf again.

        It keeps the newest exemplars of both, the KGA of the busier child,
        the larger split threshold (so it does not split straight back) and a
        split lock.
        """
        a, b = self.regions.pop(parent.left), self.regions.pop(parent.right)
        Xa, Ya, Ta = a.exemplars()
        Xb, Yb, Tb = b.exemplars()
        T = np.concatenate([Ta, Tb])
        order = np.argsort(T, kind="stable")
        busier = a if a.count >= b.count else b
        merged = self.new_region(parent.id, parent.parent, parent.depth, parent.lo, parent.hi,
                                  max(a.split_threshold, b.split_threshold), parent.quality_threshold,
                                  parent.quality_decay, busier.kga.copy())
        merged.fill(np.concatenate([Xa, Xb])[order], np.concatenate([Ya, Yb])[order], T[order])
        merged.W[...] = busier.W
        merged.lock = self.p["split_lock_count"]
        self.fit(merged)
        self.regions[parent.id] = merged
        self.merges += 1
        self.rebuild_leaves()

    def leaves(self) -> list[Region]:
        return [r for r in self.regions.values() if r.is_leaf]

    def rebuild_leaves(self) -> None:
        """Leaf ids, their positions and a flat array of their action values for scoring."""
        leaves = self.leaves()
        self.leaf_ids = [r.id for r in leaves]
        self.leaf_pos = {r.id: i for i, r in enumerate(leaves)}
        self.leaf_ql = [r.kga.action_value for r in leaves]  # the same values as Python floats
        self.leaf_q = np.array(self.leaf_ql)
        self._tilings: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]] = {}

    def lookup(self, s: list[float], C: np.ndarray) -> np.ndarray | int:
        """Leaf positions of the candidates SM = [s, C[i]], all at once (see :meth:`place`)."""
        return self.place(self.near(s), C)

    def place(self, near: list[Region], C: np.ndarray) -> np.ndarray | int:
        """Leaf positions of the candidates C among the leaves `near` whose sensor bounds hold S.

        Returns a single int when every candidate falls in the same leaf
        (the common case early on), which spares the per-candidate work.
        """
        if len(near) == 1:
            return self.leaf_pos[near[0].id]
        ns = self.n_sensors
        if self.n_actions == 1:  # the near leaves tile the action axis: one sorted search
            starts, order = self._tiling(near)
            return order[np.searchsorted(starts, C[:, 0], side="right")]
        lo = np.array([r.lo[ns:] for r in near])
        hi = np.array([r.hi[ns:] for r in near])
        Cb = C[:, None, :]
        inside = ((Cb >= lo) & (Cb < hi)).all(axis=2)
        return np.array([self.leaf_pos[r.id] for r in near])[inside.argmax(axis=1)]

    def _tiling(self, near: list[Region]) -> tuple[np.ndarray, np.ndarray]:
        """For leaves tiling the action axis: their interval starts (after the first) and
        leaf positions, in axis order; cached until the leaves change."""
        key = tuple([r.id for r in near])
        tiling = self._tilings.get(key)
        if tiling is None:
            ns = self.n_sensors
            near = sorted(near, key=lambda r: r.lo[ns])
            tiling = (np.array([r.lo[ns] for r in near[1:]]), np.array([self.leaf_pos[r.id] for r in near]))
            self._tilings[key] = tiling
        return tiling

    def near(self, s: list[float]) -> list[Region]:
        """Leaves whose sensor bounds contain s: walk the tree, taking both sides of action cuts."""
        ns = self.n_sensors
        regions = self.regions
        if len(self.leaf_ids) == 1:
            return [regions[self.leaf_ids[0]]]
        stack, out = [regions[0]], []
        while stack:
            r = stack.pop()
            if r.left is None:
                out.append(r)
            elif r.cut_dim < ns:
                stack.append(regions[r.left] if s[r.cut_dim] < r.cut_value else regions[r.right])
            else:
                stack.append(regions[r.left])
                stack.append(regions[r.right])
        return out

    def to_state(self) -> tuple[dict, dict[str, np.ndarray]]:
        """The tree as plain data: a JSON-able dict and arrays named region.<id>.<name>."""
        regions, arrays = [], {}
        for r in self.regions.values():
            meta, arrs = r.to_state()
            regions.append(meta)
            arrays.update({f"region.{r.id}.{k}": v.copy() for k, v in arrs.items()})
        return {"next_id": self.next_id, "splits": self.splits, "merges": self.merges,
                "regions": regions}, arrays

    def load(self, meta: dict, arrays: dict[str, np.ndarray]) -> None:
        """Replace the tree by a saved one (see :meth:`to_state`)."""
        p = self.p
        self.next_id, self.splits, self.merges = meta["next_id"], meta["splits"], meta["merges"]
        self.regions = {}
        for rm in meta["regions"]:
            rid = rm["id"]
            prefix = f"region.{rid}."
            arrs = {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}
            kga = KGA.from_state(self.rule, rm["kga"])
            region = Region.from_state(rm, arrs, kga, p["max_exemplars"], self.n_sensors)
            if region.is_leaf and not self.model.uses_stats:
                X, Y, _ = region.exemplars()
                region.estimator = self.model.refit(X, Y)
            self.regions[rid] = region
        self.rebuild_leaves()
