"""Prediction models of the regional experts (thesis 3.1.3, eq. 3.2).

The linear models work on a region's sufficient statistics M = Z^T Z with
Z = [SM(t), 1, S(t+1)] (so M holds G = X1^T X1 and B = X1^T Y, X1 = [SM, 1]),
which the region keeps up to date as exemplars come and go; so an update costs one small solve instead of a refit.
Coefficients are stored as one matrix W of shape (d + 1, n_sensors), the
intercept in the last row, and a prediction is ``[SM, 1] @ W``.

Any other scikit-learn regressor can be named; it is refitted on the
region's exemplars after every new one (slow, for comparison).
"""

from __future__ import annotations

from operator import mul

import numpy as np

from sculptor.cbla.params import check_value, regressors

#: Coordinate descent stops when no coefficient moved more than this in a sweep.
LASSO_TOL = 1e-9
#: Coordinate-descent sweeps of a converged fit before it tries the exact support step.
LASSO_SWEEPS = 4
#: Sweeps allowed per converged fit in all.
LASSO_MAX_SWEEPS = 50
#: Every this many appends a region's Lasso is converged (`fit`); between them
#: `update` makes one sweep over each output's support only (see `LassoModel`).
LASSO_FULL_EVERY = 4
#: Relative ridge added to G before the OLS solve so an under-determined
#: region (fewer exemplars than coefficients) still gets a finite, near
#: minimum-norm solution, as least squares by SVD would give.
OLS_RIDGE = 1e-12


class LinearModel:
    """Ordinary least squares on the sufficient statistics (scikit-learn `LinearRegression`)."""

    name = "linear"
    uses_stats = True

    def fit(self, M: np.ndarray, n: int, W: np.ndarray) -> None:
        """Write the OLS coefficients for the statistics M of n exemplars into W.

        One solve is exact, so the per-tick `update` is the same call.
        """
        if n == 0:
            W.fill(0.0)
            return
        p = W.shape[0]
        A = M[:p, :p].copy()
        A.flat[::p + 1] += OLS_RIDGE * (np.trace(A) + 1.0)
        W[...] = np.linalg.solve(A, M[:p, p:])

    def update(self, M: np.ndarray, n: int, W: np.ndarray, WT: list, sparse: list | None = None) -> None:
        """The per-tick update: the same exact solve, W's lists WT refreshed (None: sparsity not tracked)."""
        self.fit(M, n, W)
        WT[:] = W.T.tolist()
        return None


def _soft(rho: float, alpha: float) -> float:
    if rho > alpha:
        return rho - alpha
    if rho < -alpha:
        return rho + alpha
    return 0.0


class LassoModel:
    """Lasso by warm-started coordinate descent on the centred Gram matrix.

    Minimises, per sensor output independently as scikit-learn's `Lasso`
    does for a 2-D target,

        1 / (2 n) * ||y - X w - b||^2 + alpha * ||w||_1

    with an unpenalised intercept b. With C = cov(X) and c = cov(X, y)
    (both 1/n) the objective is 1/2 w^T C w - c^T w + alpha ||w||_1 + const,
    whose coordinate update is w_j = S(c_j - sum_{k != j} C_jk w_k, alpha) / C_jj.

    `fit` converges (no coefficient moves more than :data:`LASSO_TOL`; after
    :data:`LASSO_SWEEPS` sweeps the exact solution on the current support and
    signs is tried and kept when it meets the optimality conditions); it checks
    every coefficient, so a zero one that should become active does. `update`,
    for the ticks between (one exemplar came or went, moving the optimum by
    O(1/n)), tracks it cheaply: one coordinate sweep over each output's
    support only, the zero coefficients left at zero, the intercept exact for
    those coefficients. The engine converges a region every
    :data:`LASSO_FULL_EVERY` appends. Tolerance (tests/cbla/test_models.py):
    between those, the tracked model's predictions stay within 5e-3 RMS of
    the converged model's over the region's exemplars once it holds 50 of
    them (measured 2.2e-3 at most; 4e-4 from 200 exemplars on), well below
    the sensor noise the errors measure.
    """

    name = "lasso"
    uses_stats = True

    def __init__(self, alpha: float) -> None:
        self.alpha = float(alpha)

    def update(self, M: np.ndarray, n: int, W: np.ndarray, WT: list, sparse: list | None = None) -> list | None:
        """Track the optimum after a small change of M: one sweep over each output's support.

        WT is W transposed as lists (the region keeps it equal to W); both are
        updated in place. `sparse` (a list) says every coefficient is zero: then
        only the intercepts move, as the sweep would find. Returns the new
        intercepts as a new list when every coefficient is zero afterwards,
        None when that is not known.
        """
        if n == 0:
            W.fill(0.0)
            WT[:] = W.T.tolist()
            return W[-1].tolist()
        p, ns = W.shape
        d = p - 1
        inv = 1.0 / n
        if sparse:  # every output has empty support: the intercepts are the means of S(t+1)
            icpt = [v * inv for v in M[d, p:].tolist()]
            for w, b in zip(WT, icpt):
                w[d] = b
            W[d] = icpt
            return icpt
        alpha = self.alpha
        sums = M[d].tolist()  # sums of SM, n, sums of S(t+1)
        rows = None
        for o, w in enumerate(WT):
            col = p + o
            yo = sums[col] * inv
            if any(w[:d]):
                support = [j for j in range(d) if w[j] != 0.0]
                if rows is None:
                    rows = M[:d].tolist()
                    mu = [v * inv for v in sums[:d]]
                for j in support:
                    row, mj = rows[j], mu[j]
                    cjj = row[j] * inv - mj * mj
                    if cjj <= 0.0:
                        w[j] = 0.0
                        continue
                    rho = row[col] * inv - mj * yo - sum([(row[k] * inv - mj * mu[k]) * w[k]
                                                           for k in support if k != j])
                    w[j] = _soft(rho, alpha) / cjj
                yo -= sum([mu[k] * w[k] for k in support])
            w[d] = yo
        if rows is None:  # every coefficient is zero: only the intercepts changed
            icpt = [w[d] for w in WT]
            W[d] = icpt
            return icpt
        W.T[...] = WT
        return None

    def fit(self, M: np.ndarray, n: int, W: np.ndarray) -> tuple[list, list | None] | None:
        """The converged coefficients W (warm start) for the statistics M of n exemplars.

        Returns (W transposed as lists, the intercepts when every coefficient is zero
        without a sweep, else None), or None when n is 0, for the region's `WT` and `sparse`.

        Coordinate descent on every output of W, in place. Outputs whose coefficients are zero and stay optimal at zero
        (|c_j| <= alpha for every input, the KKT condition) only get their
        intercept; the others run coordinate descent. Plain Python on lists:
        for a node's handful of coefficients it beats numpy's per-call overhead.
        """
        if n == 0:
            W.fill(0.0)
            return
        p, ns = W.shape
        d = p - 1
        inv = 1.0 / n
        alpha = self.alpha
        rows = M[:p].tolist()  # rows of G = X1^T X1 (first p columns) then of B = X1^T Y
        sums = rows[d]
        mu = [v * inv for v in sums[:d]]
        WT = W.T.tolist()  # per output: its coefficients, then its intercept
        BT = M[:d, p:].T.tolist()  # per output: the column of B = X^T y (its first d entries)
        C = None
        sparse = True  # every output's coefficients are zero: only the intercept row changes
        for o in range(ns):
            yo = sums[p + o] * inv
            w = WT[o]
            w[d] = yo
            c = [b * inv - m * yo for b, m in zip(BT[o], mu)]  # c_j = cov(x_j, y)
            if not any(w[:d]):
                if max(c) <= alpha and min(c) >= -alpha:  # max |c_j| <= alpha
                    continue  # zero stays optimal: what a sweep from zero would return
            sparse = False
            if C is None:
                C = [[g - mi * mk for g, mk in zip([v * inv for v in row[:d]], mu)]
                     for row, mi in zip(rows, mu)]
            coef = self._solve_one(C, c, w[:d])
            w[:d] = coef
            w[d] = yo - sum(map(mul, mu, coef))
        if sparse:
            icpt = [w[d] for w in WT]
            W[d] = icpt
            return WT, icpt
        W.T[...] = WT
        return WT, None

    def _solve_one(self, C: list, c: list, w: list) -> list:
        """Coordinate descent for one output from warm start w; returns the new w."""
        alpha = self.alpha
        diag = [C[j][j] for j in range(len(w))]
        sweeps = 0
        while sweeps < LASSO_MAX_SWEEPS:
            sweeps += 1
            moved = 0.0
            for j, (Cj, cjj, cj) in enumerate(zip(C, diag, c)):
                old = w[j]
                if cjj <= 0.0:
                    new = 0.0
                else:  # c_j - sum_{k != j} C_jk w_k, with the dot product at C speed
                    new = _soft(cj - sum(map(mul, Cj, w)) + cjj * old, alpha) / cjj
                w[j] = new
                if abs(new - old) > moved:
                    moved = abs(new - old)
            if moved < LASSO_TOL:
                return w
            if sweeps == LASSO_SWEEPS:
                exact = self._support_solve(C, c, w)
                if exact is not None:
                    return exact
        return w

    def _support_solve(self, C: list, c: list, w: list) -> list | None:
        """The exact Lasso solution on w's support and signs, or None if it is not optimal."""
        C = np.asarray(C)
        wv = np.asarray(w)
        cv = np.asarray(c)
        active = wv != 0.0
        if not active.any():
            return None
        s = np.sign(wv[active])
        Caa = C[np.ix_(active, active)]
        try:
            wa = np.linalg.solve(Caa, cv[active] - self.alpha * s)
        except np.linalg.LinAlgError:
            return None
        if np.any(np.sign(wa) != s):
            return None
        full = np.zeros_like(wv)
        full[active] = wa
        grad = cv - C @ full
        if np.any(np.abs(grad[~active]) > self.alpha * (1 + 1e-12)):
            return None
        return full.tolist()


class SklearnModel:
    """Any scikit-learn regressor by class name, refitted on the exemplars after each append."""

    uses_stats = False

    def __init__(self, name: str) -> None:
        check_value("model", name)
        self.name = name
        self._cls = regressors()[name]

    def refit(self, X: np.ndarray, Y: np.ndarray):
        """A new estimator fitted on (X, Y), or None when there is nothing to fit yet."""
        if len(X) < 2:
            return None
        est = self._cls()
        est.fit(X, Y if Y.shape[1] > 1 else Y[:, 0])
        return est

    @staticmethod
    def predict(est, x: np.ndarray, n_sensors: int) -> np.ndarray:
        if est is None:
            return np.zeros(n_sensors)
        return np.asarray(est.predict(x[None, :]), dtype=float).reshape(n_sensors)


def make_model(model: str, lasso_alpha: float):
    """The model object for the engine's `model` parameter."""
    if model == "linear":
        return LinearModel()
    if model == "lasso":
        return LassoModel(lasso_alpha)
    return SklearnModel(model)
