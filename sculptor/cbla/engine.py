"""The CBLA engine: one node's curiosity-driven learner (thesis 3.1, Algorithm 1).

Pure numpy and plain Python: no I/O, no clock, no global random state. The
caller hands in S(t+1) each tick and gets back M(t+1) with everything a
recorder or viewer needs. Parameters follow scikit-learn conventions: stored
exactly as given, validated when the engine starts, learned state ending in
an underscore. See docs/cbla.md for the thesis symbol of every parameter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sculptor.cbla.activation import IdleMode, RelativeValue, adaptive_epsilon, output_cap
from sculptor.cbla.models import LASSO_FULL_EVERY, make_model
from sculptor.cbla.params import DEFAULTS, ParameterError, sigmoid_k, validate_params
from sculptor.cbla.tree import RegionTree

#: Learning ticks between scans for sibling regions whose models became equivalent.
MERGE_INTERVAL = 100
_FLOAT = np.dtype(float)
STATE_VERSION = 3  # 2: the pending exemplar is saved as pending_x ([S, M, 1]); 3: each KGA saves its value q
                   # and each region its quality decay


@dataclass(slots=True)
class TickResult:
    """What one tick decided, for the runtime, the recorder and viewers."""

    action: np.ndarray              # M(t+1), the action to perform now
    prediction: np.ndarray          # S'(t+2), predicted sensors after that action
    error: float | None             # RMS error of the previous prediction; None if nothing was learnt
    region: int                     # id of the region M(t+1) falls in (the next exemplar's region)
    regions: int                    # number of leaf regions
    action_value: float             # q of the chosen action's region
    best_action: np.ndarray         # the candidate with the highest action value
    epsilon: float                  # exploration probability used (eq. 3.1)
    explored: bool                  # True when a random candidate was taken
    relative_action_value: float    # eq. 3.9 of the value that set this tick's cap (`cap_value`)
    m_max: float                    # output cap (eq. 3.6); 1.0 unless activation is "sigmoid"
    idle: bool                      # True while in threshold Idle Mode
    error_region: int | None = None  # id of the region whose prediction `error` scores (None with error)


@dataclass(frozen=True)
class RegionInfo:
    """One leaf region, for recorders and the thesis' Figure 5.1 plot."""

    id: int
    parent: int | None
    depth: int
    lo: np.ndarray                  # bounds in SM space [S..., M...], lo inclusive
    hi: np.ndarray                  # hi exclusive; +-inf at the open ends
    n_exemplars: int
    coef: np.ndarray                # (n_sensors, n_sensors + n_actions); zeros for refit models
    intercept: np.ndarray           # (n_sensors,)
    mean_error: float
    action_value: float
    split_threshold: float
    sm: np.ndarray                  # exemplars SM(t), oldest first
    s_next: np.ndarray              # exemplar labels S(t+1)


class CBLAEngine:
    """Curiosity-Based Learning Algorithm for one node.

    Parameters
    ----------
    n_sensors : int
        Length of S, the node's normalised (0..1) sensor vector.
    n_actions : int
        Length of M, the node's action vector.
    seed : int or None
        Seed of the engine's own numpy Generator.
    **params
        Engine parameters by their contract names (docs/contracts.md);
        missing ones take :data:`sculptor.cbla.params.DEFAULTS`.
    """

    def __init__(self, n_sensors: int = 1, n_actions: int = 1, seed: int | None = None, **params: Any) -> None:
        self.n_sensors = n_sensors
        self.n_actions = n_actions
        self.seed = seed
        self.params = dict(params)
        self.started_ = False

    # -- scikit-learn style parameter access -------------------------------------------
    def get_params(self) -> dict[str, Any]:
        """The constructor arguments exactly as given."""
        return {"n_sensors": self.n_sensors, "n_actions": self.n_actions, "seed": self.seed, **self.params}

    def set_params(self, **params: Any) -> CBLAEngine:
        """Change parameters before the engine has started."""
        if self.started_:
            raise ParameterError("CBLA parameters cannot change after the engine started; build a new engine")
        for name in ("n_sensors", "n_actions", "seed"):
            if name in params:
                setattr(self, name, params.pop(name))
        self.params.update(params)
        return self

    # -- public API ---------------------------------------------------------------------
    def tick(self, sensors, taken=None) -> TickResult:
        """One step of Algorithm 1: learn from S(t+1), then choose M(t+1).

        Scores the pending prediction S'(t+1) against `sensors`, adds the
        exemplar [SM(t), S(t+1)] to its region, updates the region's model,
        KGA and action value, maybe splits, then selects the next action.

        `taken`, when given, is the action M(t) the node actually performed
        instead of the one this engine chose (a reflex took over): the
        exemplar is [S(t), taken, S(t+1)], learnt in the region `taken` falls
        in and scored against that region's prediction for it, so what
        another engine did is an exemplar rather than a gap.
        """
        if taken is not None and self.started_ and self.pending_region_ is not None:
            self._retake(taken)
        if (self.started_ and type(sensors) is np.ndarray and sensors.dtype is _FLOAT
                and sensors.shape == self._sensor_shape):  # the runtime's case, _sensors inline
            s = sensors.tolist()
            if not all(map(math.isfinite, s)):
                raise ValueError(f"CBLA tick: sensor values must be finite numbers, got {s}")
        else:
            s = self._sensors(sensors)
        scored = self.pending_region_
        if scored is None:
            return self._act(s, None, None, None)
        error, q = self._learn(s)
        return self._act(s, error, q, scored)

    def resume(self, sensors) -> TickResult:
        """Choose an action for `sensors` without learning: the previous transition was not ours.

        Used when the runtime switches back from the prescribed engine.
        """
        s = self._sensors(sensors)
        self.pending_region_ = None
        return self._act(s, None, None, None)

    def regions(self) -> list[RegionInfo]:
        """The leaf regions, in order of creation."""
        self._ensure_started()
        out = []
        d = self.n_sensors + self.n_actions
        for r in sorted(self.tree_.leaves(), key=lambda r: r.id):
            sm, s_next, _ = r.exemplars()
            coef = r.W[:d].T.copy() if self.model_.uses_stats else np.zeros((self.n_sensors, d))
            icpt = r.W[d].copy() if self.model_.uses_stats else np.zeros(self.n_sensors)
            out.append(RegionInfo(r.id, r.parent, r.depth, r.lo.copy(), r.hi.copy(), r.count, coef, icpt,
                                  r.kga.mean_error, r.kga.action_value, r.split_threshold, sm, s_next))
        return out

    @property
    def splits_(self) -> int:
        """Splits so far."""
        return self.tree_.splits

    @property
    def merges_(self) -> int:
        """Merges of sibling regions so far."""
        return self.tree_.merges

    # -- start-up -----------------------------------------------------------------------
    def _ensure_started(self) -> None:
        if not self.started_:
            self._start()

    def _start(self) -> None:
        """Validate the parameters and build the learned state (scikit-learn's fit-time check)."""
        validate_params(self.params, self.n_sensors, self.n_actions)
        if self.seed is not None and (not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0):
            raise ParameterError(f"CBLA parameter 'seed' = {self.seed!r}: expected a non-negative integer or None")
        p = {**DEFAULTS, **self.params}
        self.p_ = p
        self.model_ = make_model(p["model"], p["lasso_alpha"])
        self.rng_ = np.random.default_rng(self.seed)
        self.k_ = sigmoid_k(p)
        ns, na = self.n_sensors, self.n_actions
        self.d_ = ns + na
        if p["actions"] is not None:
            self.actions_ = np.array(p["actions"], dtype=float).reshape(-1, na)
            self.action_lo_ = self.actions_.min(axis=0)
            self.action_hi_ = self.actions_.max(axis=0)
        else:
            self.actions_ = None
            self.action_lo_ = np.full(na, float(p["action_range"][0]))
            self.action_hi_ = np.full(na, float(p["action_range"][1]))
        self.action_span_ = float(self.action_hi_[0] - self.action_lo_[0])
        self.action_lo0_ = float(self.action_lo_[0])
        self.action_offset_ = bool(np.any(self.action_lo_ != 0.0))
        self._cand = np.empty((p["n_candidates"], na))  # reused each tick; results copy out of it
        if p["idle_action"] is not None:
            self.idle_action_ = np.array(p["idle_action"], dtype=float).reshape(na)
        elif self.actions_ is not None:
            self.idle_action_ = self.actions_[np.argmin(np.abs(self.actions_).sum(axis=1))].copy()
        else:
            self.idle_action_ = self.action_lo_.copy()
        self.rel_ = RelativeValue(p["rel_window"], p["sensitivity"])
        self.idle_rel_ = RelativeValue(p["idle_window"], p["sensitivity"])
        self.idle_mode_ = IdleMode(p["idle_enter_threshold"], p["idle_exit_threshold"], p["idle_min_active"],
                                   p["idle_change_threshold"])
        self.last_rel_ = 0.0
        self.tick_ = 0
        self.learned_ = 0
        self.tree_ = RegionTree(p, self.model_, ns, na, self.rng_)
        self.pending_x_ = [0.0] * self.d_ + [1.0]  # [S(t), M(t), 1] of the pending prediction
        self.pending_pred_ = [0.0] * ns  # S'(t+1) as floats, for the next tick's error
        self.pending_region_ = None
        self._bind()
        self.started_ = True

    def _bind(self) -> None:
        """Per-tick constants from the parameters, bound once (no dict lookups per tick)."""
        p = self.p_
        activation = p["activation"]
        self._sigmoid = activation == "sigmoid"
        self._idle_on = activation == "idle"
        self._cap_b = p["sigmoid_b"]
        self._cap_from_best = p["cap_value"] == "best"
        self._adaptive = p["exploration"] == "adaptive"
        self._epsilon = p["epsilon"]
        self._eps_min, self._eps_max = p["eps_min"], p["eps_max"]
        self._q_min, self._q_max = p["q_min"], p["q_max"]
        self._idle_probability = p["idle_probability"]
        self._sampled_one = self.actions_ is None and self.n_actions == 1
        self._lasso_or_ols = self.model_.uses_stats
        self._sensor_shape = (self.n_sensors,)

    def _sensors(self, sensors) -> list[float]:
        """S(t+1) checked, as a list of floats (cheaper than an array for the scalar work)."""
        if not self.started_:
            self._start()
        if type(sensors) is np.ndarray and sensors.dtype is _FLOAT and sensors.ndim == 1:
            s = sensors  # the runtime's case: no conversion
        else:
            s = np.asarray(sensors, dtype=float)
        if s.ndim != 1 or s.shape[0] != self.n_sensors:
            s = s.reshape(-1)
            if s.shape != (self.n_sensors,):
                raise ValueError(f"CBLA tick: expected {self.n_sensors} sensor value(s), got {s.size}")
        s_list = s.tolist()
        if not all(map(math.isfinite, s_list)):  # cheaper than numpy for a few values
            raise ValueError(f"CBLA tick: sensor values must be finite numbers, got {s_list}")
        return s_list

    # -- learning (Algorithm 1, lines 8-11) ---------------------------------------------
    def _learn(self, s: list[float]) -> tuple[float, float]:
        """Score the pending prediction, store the exemplar, update the expert; (error, q)."""
        tree = self.tree_
        region = tree.regions[self.pending_region_]
        # RMS over sensors (IAC step 6); plain floats are cheaper than numpy for a few values
        error = math.sqrt(sum([(a - b) ** 2 for a, b in zip(s, self.pending_pred_)])
                          / self.n_sensors)
        region.add(self.pending_x_ + s, self.tick_)  # [SM(t), 1, S(t+1)]
        if self._lasso_or_ols and region.appends % LASSO_FULL_EVERY:  # tree.fit(track=True), inline
            region.sparse = self.model_.update(region.M, region.count, region.W, region.WT, region.sparse)
        else:
            tree.fit(region, track=True)
        mean_error, q = region.kga.add_error(error)  # reward and action value (IAC steps 6-10)
        tree.set_value(region, q)
        self.learned_ += 1
        tree.maybe_split(region, mean_error)
        if self.learned_ % MERGE_INTERVAL == 0:
            tree.merge_equivalent()
        return error, q

    # -- acting (Algorithm 1, lines 4-7 and 9) ------------------------------------------
    def _act(self, s: list[float], error: float | None, q: float | None, scored: int | None) -> TickResult:
        """Activation, candidate scoring, epsilon-greedy choice and the next prediction."""
        rng = self.rng_
        if q is not None:
            if not self._cap_from_best:
                self.last_rel_ = self.rel_.update(q)  # eq. 3.7-3.9 of the value just learnt
            if self._idle_on:
                self.idle_mode_.update(self.idle_rel_.update(q))
        rel = self.last_rel_
        m_max = output_cap(rel, self._cap_b, self.k_) if self._sigmoid else 1.0  # eq. 3.6
        idle = self._idle_on and self.idle_mode_.idle
        tree = self.tree_
        leaf_ids = tree.leaf_ids
        near = [tree.regions[leaf_ids[0]]] if len(leaf_ids) == 1 else tree.near(s)
        a_best = None
        if len(near) == 1 and self.actions_ is None:
            # One region holds every sampled candidate, so all values tie and the best is
            # simply the first sample: draw that one (and, on exploring, one more) instead
            # of 100 (the same distribution of actions).
            C = None
            where = tree.leaf_pos[near[0].id]
            if self._sampled_one:  # _draw, inline, keeping the float
                a_best = self.action_lo0_ + rng.random() * (m_max * self.action_span_)
                best_action = np.array([a_best])
            else:
                best_action = self._draw(m_max)
            q_best = tree.leaf_ql[where]
        else:
            C = self._candidates(m_max)
            where = tree.place(near, C)
            if isinstance(where, int):  # one region holds every candidate: all values tie
                best = int(rng.integers(len(C))) if self.actions_ is not None and len(C) > 1 else 0
                q_best = float(tree.leaf_q[where])
            else:
                values = tree.leaf_q[where]
                if self.actions_ is not None:  # a fixed list: break ties at random
                    ties = np.flatnonzero(values == values.max())
                    best = int(ties[rng.integers(len(ties))]) if len(ties) > 1 else int(ties[0])
                else:  # sampled candidates are already in random order
                    best = int(values.argmax())
                q_best = float(values[best])
            best_action = C[best].copy()
        if self._cap_from_best:  # eq. 3.7-3.9 of the best candidate's value: the next tick's cap
            self.last_rel_ = self.rel_.update(q_best)
        if self._adaptive:  # eq. 3.1
            eps = adaptive_epsilon(q_best, self._eps_min, self._eps_max, self._q_min, self._q_max)
        else:
            eps = self._epsilon
        explored = False
        if idle and rng.random() < self._idle_probability:
            action = self.idle_action_.copy()
            region_pos = tree.lookup(s, action[None, :])
            region_pos = region_pos if isinstance(region_pos, int) else int(region_pos[0])
            x1 = s + action.tolist()
            x1.append(1.0)
        else:
            explored = rng.random() < eps
            if C is None:
                region_pos = where
                if a_best is not None:
                    if explored:
                        a = self.action_lo0_ + rng.random() * (m_max * self.action_span_)
                    else:
                        a = a_best
                    action = np.array([a])
                    x1 = s + [a, 1.0]
                else:
                    action = self._draw(m_max) if explored else best_action.copy()
                    x1 = s + action.tolist()
                    x1.append(1.0)
            else:
                chosen = int(rng.integers(len(C))) if explored else best
                action = C[chosen].copy()
                region_pos = where if isinstance(where, int) else int(where[chosen])
                x1 = s + action.tolist()
                x1.append(1.0)
        region = tree.regions[tree.leaf_ids[region_pos]]
        self.pending_x_ = x1  # [S(t+1), M(t+1), 1]
        prediction, self.pending_pred_ = self._predict(region, x1)
        self.pending_region_ = region.id
        self.tick_ += 1
        return TickResult(action, prediction, error, region.id, len(tree.leaf_ids),
                          tree.leaf_ql[region_pos], best_action, eps, explored,
                          rel, m_max, idle, scored)

    def _predict(self, region, x1: list[float]) -> tuple[np.ndarray, list[float]]:
        """S' for x1 = [S, M, 1] by the region's expert, as an array and as floats."""
        pred = region.sparse
        if pred is not None:
            # Every coefficient is zero, so [S, M, 1] W is exactly the intercepts (finite
            # x times zero adds only zeros); a zero intercept goes the general way (its sign).
            if 0.0 in pred:
                prediction = np.dot(x1, region.W)
                return prediction, prediction.tolist()
            return np.array(pred), pred
        tree = self.tree_
        prediction = np.dot(x1, region.W) if tree.uses_stats else tree.predict(region, x1)
        return prediction, prediction.tolist()

    def _retake(self, taken) -> None:
        """Re-aim the pending exemplar at the action actually performed: its region and that region's prediction."""
        a = np.asarray(taken, dtype=float).reshape(-1)
        if a.shape != (self.n_actions,) or not np.isfinite(a).all():
            raise ValueError(f"CBLA tick: 'taken' must be {self.n_actions} finite action value(s), got {taken!r}")
        a = np.minimum(np.maximum(a, self.action_lo_), self.action_hi_)
        s = self.pending_x_[:self.n_sensors]
        tree = self.tree_
        pos = tree.lookup(s, a[None, :])
        region = tree.regions[tree.leaf_ids[pos if isinstance(pos, int) else int(pos[0])]]
        x1 = s + a.tolist()
        x1.append(1.0)
        self.pending_x_ = x1
        self.pending_pred_ = self._predict(region, x1)[1]
        self.pending_region_ = region.id

    def _draw(self, m_max: float) -> np.ndarray:
        """One uniform sample of the action range under the output cap m_max (a new array)."""
        scale = m_max * self.action_span_
        if self.n_actions == 1:  # a scalar draw: cheaper than a one-element array's arithmetic
            return np.array([self.action_lo0_ + self.rng_.random() * scale])
        return self.action_lo_ + self.rng_.random(self.n_actions) * scale

    def _candidates(self, m_max: float) -> np.ndarray:
        """Possible actions M'(t+1), limited to the output cap m_max of the action range.

        A discrete list as given (those under the cap); otherwise `n_candidates`
        uniform samples of the capped range (a reused buffer: callers copy
        what they keep).
        """
        lo, hi = self.action_lo_, self.action_hi_
        if self.actions_ is not None:
            if m_max >= 1.0:
                return self.actions_
            ok = (self.actions_ <= lo + m_max * (hi - lo)).all(axis=1)
            return self.actions_[ok] if ok.any() else self.idle_action_[None, :]
        C = self.rng_.random(out=self._cand)
        scale = m_max * self.action_span_
        if scale != 1.0:
            C *= scale
        if self.action_offset_:
            C += lo
        return C

    # -- state --------------------------------------------------------------------------
    def get_state(self) -> tuple[dict, dict[str, np.ndarray]]:
        """The whole engine as plain data: a JSON-able dict and named numpy arrays."""
        self._ensure_started()
        tree_meta, arrays = self.tree_.to_state()
        arrays["pending_x"] = np.array(self.pending_x_)
        arrays["pending_pred"] = np.array(self.pending_pred_)
        meta = {
            "version": STATE_VERSION,
            "n_sensors": self.n_sensors, "n_actions": self.n_actions, "seed": self.seed,
            "params": _jsonable(self.params),
            "rng": _jsonable(self.rng_.bit_generator.state),
            "tick": self.tick_, "learned": self.learned_,
            "pending_region": self.pending_region_, "last_rel": self.last_rel_,
            "rel": self.rel_.to_state(), "idle_rel": self.idle_rel_.to_state(),
            "idle_mode": self.idle_mode_.to_state(), "tree": tree_meta,
        }
        return meta, arrays

    @classmethod
    def from_state(cls, meta: dict, arrays: dict[str, np.ndarray]) -> CBLAEngine:
        """An engine that continues exactly where the saved one stopped."""
        if meta.get("version") != STATE_VERSION:
            raise ValueError(f"CBLA state version {meta.get('version')!r} is not supported "
                             f"(this sculptor reads version {STATE_VERSION})")
        engine = cls(n_sensors=meta["n_sensors"], n_actions=meta["n_actions"], seed=meta["seed"],
                     **meta["params"])
        engine._start()
        engine.rng_.bit_generator.state = meta["rng"]
        engine.tick_, engine.learned_ = meta["tick"], meta["learned"]
        engine.pending_region_ = meta["pending_region"]
        engine.last_rel_ = float(meta["last_rel"])
        engine.rel_.load(meta["rel"])
        engine.idle_rel_.load(meta["idle_rel"])
        engine.idle_mode_.load(meta["idle_mode"])
        engine.pending_x_ = np.asarray(arrays["pending_x"], dtype=float).tolist()
        engine.pending_pred_ = np.asarray(arrays["pending_pred"], dtype=float).tolist()
        engine.tree_.load(meta["tree"], arrays)
        return engine


def _jsonable(value: Any) -> Any:
    """Tuples to lists and numpy scalars to Python numbers, recursively."""
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
