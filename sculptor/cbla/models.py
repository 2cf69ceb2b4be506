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

import difflib

import numpy as np

from sculptor.cbla.params import ParameterError

#: Coordinate descent stops when no coefficient moved more than this in a sweep.
LASSO_TOL = 1e-9
#: Coordinate-descent sweeps allowed per update before the exact support step.
LASSO_SWEEPS = 4
#: Sweeps allowed per update in all; the next update continues warm-started.
LASSO_MAX_SWEEPS = 50
#: Relative ridge added to G before the OLS solve so an under-determined
#: region (fewer exemplars than coefficients) still gets a finite, near
#: minimum-norm solution, as least squares by SVD would give.
OLS_RIDGE = 1e-12


class LinearModel:
    """Ordinary least squares on the sufficient statistics (scikit-learn `LinearRegression`)."""

    name = "linear"
    uses_stats = True

    def fit(self, M: np.ndarray, n: int, W: np.ndarray) -> None:
        """Write the OLS coefficients for the statistics M of n exemplars into W."""
        if n == 0:
            W.fill(0.0)
            return
        p = W.shape[0]
        A = M[:p, :p].copy()
        A.flat[::p + 1] += OLS_RIDGE * (np.trace(A) + 1.0)
        W[...] = np.linalg.solve(A, M[:p, p:])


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
    After a few sweeps the exact solution on the current support and signs is
    tried (one small solve) and kept when it meets the optimality conditions.
    """

    name = "lasso"
    uses_stats = True

    def __init__(self, alpha: float) -> None:
        self.alpha = float(alpha)

    def fit(self, M: np.ndarray, n: int, W: np.ndarray) -> None:
        """Update the coefficients W (warm start) for the statistics M of n exemplars.

        Outputs whose coefficients are zero and stay optimal at zero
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
        B = M[:p, p:].tolist()  # X1^T Y: rows of the inputs, then the sums of Y
        mu = [v * inv for v in M[d, :d].tolist()]
        ybar = [v * inv for v in B[d]]
        WT = W.T.tolist()  # per output: its coefficients, then its intercept
        C = None
        for o in range(ns):
            yo = ybar[o]
            c = [B[j][o] * inv - mu[j] * yo for j in range(d)]
            w = WT[o]
            if not any(w[:d]) and max(map(abs, c)) <= alpha:
                w[d] = yo  # zero stays optimal: what a sweep from zero would return
                continue
            if C is None:
                G = M[:d, :d].tolist()
                C = [[G[i][k] * inv - mu[i] * mu[k] for k in range(d)] for i in range(d)]
            coef = self._solve_one(C, c, w[:d])
            w[:d] = coef
            w[d] = yo - sum([a * b for a, b in zip(mu, coef)])
        W.T[...] = WT

    def _solve_one(self, C: list, c: list, w: list) -> list:
        """Coordinate descent for one output from warm start w; returns the new w."""
        alpha = self.alpha
        d = len(w)
        sweeps = 0
        while sweeps < LASSO_MAX_SWEEPS:
            sweeps += 1
            moved = 0.0
            nonzero = [k for k in range(d) if w[k] != 0.0]
            for j in range(d):
                Cj = C[j]
                cjj = Cj[j]
                old = w[j]
                if cjj <= 0.0:
                    new = 0.0
                else:
                    rho = c[j] - sum([Cj[k] * w[k] for k in nonzero if k != j])  # only the support
                    new = _soft(rho, alpha) / cjj
                w[j] = new
                if (new == 0.0) != (old == 0.0):  # the support changed
                    nonzero = [k for k in range(d) if w[k] != 0.0]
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
        from sklearn.utils import all_estimators  # heavy; only when a named regressor is asked for

        regressors = dict(all_estimators(type_filter="regressor"))
        if name not in regressors:
            close = difflib.get_close_matches(name, regressors, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ParameterError(
                f"CBLA parameter 'model' = {name!r}: expected 'linear', 'lasso' or a "
                f"scikit-learn regressor class name{hint}")
        self.name = name
        self._cls = regressors[name]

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
