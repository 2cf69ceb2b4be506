"""The divide-and-zoom-in cut search (thesis 3.1.5, Figure 3.6) against brute force."""

import numpy as np

from sculptor.cbla.split import SortedDimension, divide_and_zoom, find_cut


def _curve(rng, n):
    """A bumpy relative-variance-like curve with several local minima."""
    x = np.linspace(0, 1, n)
    return 1.0 + 0.3 * np.sin(rng.uniform(3, 12) * x + rng.uniform(0, 6)) + 0.05 * rng.normal(size=n)


def test_exhaustive_when_k_covers_every_candidate():
    rng = np.random.default_rng(0)
    for n in (3, 7, 12):
        f = _curve(rng, n)
        i, v, used = divide_and_zoom(n, lambda idx: f[idx], k=n + 1, rounds=4)
        assert i == int(f.argmin()) and used == n


def test_result_is_a_local_minimum_of_the_candidates():
    rng = np.random.default_rng(1)
    for _ in range(200):
        n = int(rng.integers(20, 400))
        f = _curve(rng, n)
        i, v, used = divide_and_zoom(n, lambda idx: f[idx], k=5, rounds=4)
        assert v == f[i]
        left = f[i - 1] if i > 0 else np.inf
        right = f[i + 1] if i < n - 1 else np.inf
        assert v <= left and v <= right, "divide-and-zoom must end in a local minimum"
        assert used < n or n <= 30


def test_no_worse_than_random_cuts_with_the_same_number_of_evaluations():
    """Over 300 bumpy, noisy curves the search beats or ties random cuts in at least
    70 % of cases (measured: 79 %) and its mean gap to the global minimum is below
    0.75 of the random cuts' gap (measured: 0.51); k = 5, 4 rounds."""
    rng = np.random.default_rng(2)
    wins, dz_gap, rnd_gap = 0, [], []
    for _ in range(300):
        n = int(rng.integers(60, 500))
        f = _curve(rng, n)
        i, v, used = divide_and_zoom(n, lambda idx: f[idx], k=5, rounds=4)
        r = f[rng.choice(n, size=used, replace=False)].min()
        wins += v <= r
        dz_gap.append(v - f.min())
        rnd_gap.append(r - f.min())
    assert wins >= 0.7 * 300
    assert np.mean(dz_gap) < 0.75 * np.mean(rnd_gap)


def test_find_cut_matches_brute_force_on_a_clean_step():
    rng = np.random.default_rng(3)
    n = 300
    X = rng.uniform(size=(n, 2))
    Y = np.where(X[:, 1] < 0.37, 0.1, 0.9)[:, None] + 0.01 * rng.normal(size=(n, 1))
    cut = find_cut(X, Y, k=5, rounds=4, min_child=3)
    assert cut.dim == 1 and abs(cut.value - 0.37) < 0.02 and cut.quality > 0.95
    # brute force over every allowed cut of dimension 1 gives the same relative variance
    sd = SortedDimension(X[:, 1], Y[:, 0] - Y[:, 0].mean(), min_child=3)
    assert np.isclose(sd.relative_variance(sd.positions).min(), cut.relative_variance)
    assert cut.evaluations < 2 * (n - 5)


def test_find_cut_uses_the_leading_principal_component_of_the_labels():
    rng = np.random.default_rng(4)
    n = 200
    X = rng.uniform(size=(n, 1))
    step = np.where(X[:, 0] < 0.5, -1.0, 1.0)
    Y = np.column_stack([step, step]) * 0.5 + 0.01 * rng.normal(size=(n, 2))
    cut = find_cut(X, Y, k=5, rounds=4, min_child=2)
    assert cut.dim == 0 and abs(cut.value - 0.5) < 0.02


def test_no_cut_when_children_would_be_too_small():
    X = np.array([[0.0], [1.0], [2.0]])
    Y = np.array([[0.0], [1.0], [2.0]])
    assert find_cut(X, Y, k=5, rounds=4, min_child=2) is None
