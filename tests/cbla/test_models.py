"""The regional models agree with scikit-learn on the same data.

Tolerances: OLS within 1e-8 of `LinearRegression`; Lasso within 1e-6 of
`Lasso(tol=1e-12)` (sklearn's objective 1/(2n)||y - Xw - b||^2 + alpha||w||_1).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.linear_model import Lasso, LinearRegression

from sculptor.cbla.kga import KGA, ValueRule
from sculptor.cbla.models import LASSO_FULL_EVERY, LassoModel, LinearModel, SklearnModel
from sculptor.cbla.params import ParameterError
from sculptor.cbla.region import Region


def _region(d, ns, capacity):
    return Region(id=0, parent=None, depth=0, lo=np.full(d, -np.inf), hi=np.full(d, np.inf),
                  split_threshold=40, quality_threshold=0.0, quality_decay=0.9, kga=KGA(ValueRule(2, 2, 1)), capacity=capacity,
                  n_sensors=ns)


def _stream(seed, n, d, ns):
    rng = np.random.default_rng(seed)
    X = rng.uniform(size=(n, d))
    true = rng.normal(size=(d, ns))
    true[0] = 0.0  # a useless input, which Lasso should drive to zero
    Y = 0.2 + X @ true * 0.3 + 0.02 * rng.normal(size=(n, ns))
    return X, Y


def _feed(region, X, Y, model, fit_every=True):
    z = np.ones(X.shape[1] + 1 + Y.shape[1])
    for t, (x, y) in enumerate(zip(X, Y)):
        z[:X.shape[1]] = x
        z[X.shape[1] + 1:] = y
        region.add(z, t)
        if fit_every:
            model.fit(region.M, region.count, region.W)


@pytest.mark.parametrize("d,ns", [(2, 1), (4, 3)])
def test_ols_on_sufficient_statistics_matches_linear_regression(d, ns):
    X, Y = _stream(0, 900, d, ns)
    region = _region(d, ns, capacity=300)  # ring drops the 600 oldest
    model = LinearModel()
    _feed(region, X, Y, model, fit_every=False)
    model.fit(region.M, region.count, region.W)
    ref = LinearRegression().fit(X[-300:], Y[-300:])
    np.testing.assert_allclose(region.W[:d].T, ref.coef_, atol=1e-8)
    np.testing.assert_allclose(region.W[d], ref.intercept_, atol=1e-8)


@pytest.mark.parametrize("d,ns,alpha", [(2, 1, 0.02), (4, 3, 0.02), (4, 3, 0.002)])
def test_incremental_lasso_matches_sklearn_lasso(d, ns, alpha):
    X, Y = _stream(1, 700, d, ns)
    region = _region(d, ns, capacity=250)
    model = LassoModel(alpha)
    _feed(region, X, Y, model)  # warm-started, a few sweeps per append, with removals
    ref = Lasso(alpha=alpha, tol=1e-12, max_iter=100_000).fit(X[-250:], Y[-250:])
    np.testing.assert_allclose(region.W[:d].T, ref.coef_.reshape(ns, d), atol=1e-6)
    np.testing.assert_allclose(region.W[d], np.ravel(ref.intercept_), atol=1e-6)
    if alpha == 0.02:
        assert np.all(region.W[0] == 0.0), "the useless input is dropped exactly"


def test_lasso_from_cold_start_on_correlated_inputs():
    rng = np.random.default_rng(5)
    a = rng.uniform(size=400)
    X = np.column_stack([a, a + 0.01 * rng.normal(size=400), rng.uniform(size=400)])
    Y = (0.5 * a + 0.1 * X[:, 2])[:, None] + 0.01 * rng.normal(size=(400, 1))
    region = _region(3, 1, capacity=400)
    model = LassoModel(0.001)
    _feed(region, X, Y, model, fit_every=False)
    for _ in range(5):  # the engine refits after every append; a few calls converge it
        model.fit(region.M, region.count, region.W)
    ref = Lasso(alpha=0.001, tol=1e-12, max_iter=100_000).fit(X, Y[:, 0])
    np.testing.assert_allclose(region.W[:3, 0], ref.coef_, atol=1e-6)


def test_statistics_are_rebuilt_so_rounding_cannot_accumulate():
    X, Y = _stream(2, 5000, 2, 1)
    region = _region(2, 1, capacity=100)
    _feed(region, X, Y, LinearModel(), fit_every=False)
    Z = region.Z[:region.count]
    np.testing.assert_allclose(region.M, Z.T @ Z, rtol=1e-12, atol=1e-10)


def test_named_sklearn_regressor_is_refitted():
    X, Y = _stream(3, 200, 2, 1)
    model = SklearnModel("Ridge")
    est = model.refit(X, Y)
    pred = model.predict(est, X[0], 1)
    assert pred.shape == (1,) and abs(pred[0] - Y[0, 0]) < 0.1
    with pytest.raises(ParameterError, match="did you mean 'Ridge'"):
        SklearnModel("Ridgee")


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(12, 200), alpha=st.floats(1e-4, 0.2))
def test_lasso_meets_its_optimality_conditions(seed, n, alpha):
    """KKT of sklearn's objective: |c_j - (C w)_j| <= alpha for zero w_j, = alpha sign(w_j) otherwise."""
    rng = np.random.default_rng(seed)
    d = 3
    X = rng.uniform(size=(n, d))
    Y = (X @ rng.normal(size=(d, 2)) * 0.2 + 0.05 * rng.normal(size=(n, 2)))
    region = _region(d, 2, capacity=n)
    model = LassoModel(alpha)
    _feed(region, X, Y, model, fit_every=False)
    for _ in range(20):
        model.fit(region.M, region.count, region.W)
    Xc = X - X.mean(axis=0)
    C = Xc.T @ Xc / n
    c = Xc.T @ (Y - Y.mean(axis=0)) / n
    W = region.W[:d]
    grad = c - C @ W
    zero = W == 0.0
    assert np.all(np.abs(grad[zero]) <= alpha + 1e-7)
    np.testing.assert_allclose(grad[~zero], alpha * np.sign(W[~zero]), atol=1e-6)


@pytest.mark.parametrize("d,ns,alpha", [(5, 4, 0.02), (4, 3, 0.002)])
def test_tracked_lasso_stays_close_to_the_converged_one(d, ns, alpha):
    """The engine's cadence (`RegionTree.fit(track=True)`): `update` each append, `fit`
    every LASSO_FULL_EVERY (4). After each append the tracked model's predictions differ
    from the converged model's by at most 5e-3 RMS over the region's exemplars once
    it holds 50 (measured when set: 2.2e-3 and 3.3e-4; from 200 exemplars on 3.7e-4
    and 6.5e-5), well below the 0.02 noise of the stream."""
    X, Y = _stream(4, 1500, d, ns)
    region = _region(d, ns, capacity=400)
    model = LassoModel(alpha)
    exact = np.zeros_like(region.W)
    z = np.ones(d + 1 + ns)
    worst = 0.0
    for t, (x, y) in enumerate(zip(X, Y)):
        z[:d], z[d + 1:] = x, y
        region.add(z, t)
        if region.appends % LASSO_FULL_EVERY:
            model.update(region.M, region.count, region.W, region.WT)
        else:
            model.fit(region.M, region.count, region.W)
            region.WT = region.W.T.tolist()
        np.testing.assert_array_equal(region.W.T, np.array(region.WT))  # lists and array agree
        if region.count >= 50:
            exact[...] = region.W
            model.fit(region.M, region.count, exact)
            X1 = np.column_stack([region.Z[:region.count, :d], np.ones(region.count)])
            worst = max(worst, float(np.sqrt(np.mean((X1 @ (region.W - exact)) ** 2))))
    assert worst <= 5e-3
