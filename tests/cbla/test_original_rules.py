"""The original engines' rules, each against values worked out by hand.

The action value (Algorithm 1, line 10) as the 2015 engine's cumulative
q += rate x reward or the 2016 original's mean of the last rewards; reward
rounding; split children at q = 0 or inheriting; the split-quality decay
compounding per level, d (2 - d), or constant; and the output cap (eq.
3.6-3.9) driven by the best candidate's value (the next tick's cap) or by the
value just learnt (this tick's); the 2015 engine's random cut search. See
docs/cbla.md, "Where sculptor differs".
"""

import math

import numpy as np
import pytest

from sculptor.cbla import CBLAEngine
from sculptor.cbla import tree as tree_module
from sculptor.cbla.activation import RelativeValue, output_cap
from sculptor.cbla.kga import KGA, ValueRule
from sculptor.cbla.params import sigmoid_k
from sculptor.cbla.split import normalised_variance, random_cut

from .spies import record_results


def test_cumulative_action_value_by_hand():
    kga = KGA(ValueRule(window=2, offset=1, smoothing=1, rate=0.25, initial_error=0.0))
    assert kga.errors == [0.0, 0.0, 0.0]
    # ring [0, 0, 0.4]: <e> = 0.2, metaM = mean([0, 0]) = 0 -> reward -0.2, q = 0.25 x -0.2
    assert kga.add_error(0.4) == pytest.approx((0.2, -0.05))
    # ring [0, 0.4, 0.2]: <e> = 0.3, metaM = 0.2 -> reward -0.1, q = -0.05 - 0.025
    assert kga.add_error(0.2) == pytest.approx((0.3, -0.075))
    # ring [0.4, 0.2, 0.1]: <e> = 0.15, metaM = 0.3 -> reward 0.15, q = -0.075 + 0.0375
    assert kga.add_error(0.1) == pytest.approx((0.15, -0.0375))


def test_mean_action_value_and_reward_rounding_by_hand():
    kga = KGA(ValueRule(window=1, offset=1, smoothing=2, rounding=0.01, initial_error=1.0))
    # ring [1, 0.333]: reward 1 - 0.333 = 0.667 -> 0.67; q = 0.67 (one reward so far)
    assert kga.add(0.333) == pytest.approx(0.67)
    assert kga.action_value == pytest.approx(0.67)
    # ring [0.333, 0.5]: reward -0.167 -> -0.17; q = mean(0.67, -0.17) = 0.25
    assert kga.add(0.5) == pytest.approx(-0.17)
    assert kga.action_value == pytest.approx(0.25)


def test_a_child_starts_at_zero_then_averages_the_rewards_it_inherited():
    parent = KGA(ValueRule(window=1, offset=1, smoothing=3))
    for e in (0.8, 0.5, 0.4):        # rewards 0.2, 0.3, 0.1: q = 0.2
        parent.add(e)
    assert parent.action_value == pytest.approx(0.2)
    child = parent.copy(keep_value=False)
    assert child.action_value == 0.0 and child.rewards == parent.rewards
    # ring [0.4, 0.1]: reward 0.3; q = mean of the last 3 rewards (0.3, 0.1, 0.3), two of them inherited
    child.add(0.1)
    assert child.action_value == pytest.approx(0.7 / 3)
    assert parent.copy().action_value == pytest.approx(0.2)  # a merged region keeps its value


def _step_engine(**params) -> CBLAEngine:
    base = dict(exploration="fixed", epsilon=1.0, mean_error_threshold=0.0, split_threshold_growth=1.0,
                split_threshold=30, split_quality=0.0, activation="none")
    return CBLAEngine(n_sensors=1, n_actions=1, seed=0, **{**base, **params})


def _run_steps(engine: CBLAEngine, ticks: int, levels=(0.1, 0.3, 0.6, 0.9)) -> None:
    """Random actions on a staircase plant: every region keeps a clean cut to make."""
    s = [0.5]
    for _ in range(ticks):
        r = engine.tick(s)
        s = [levels[min(int(r.action[0] * len(levels)), len(levels) - 1)]]


@pytest.mark.parametrize("child_value", ["zero", "inherit"])
def test_split_children_start_at_zero_or_with_the_parents_value(child_value):
    engine = _step_engine(child_value=child_value, action_value="cumulative", value_rate=0.25)
    s = [0.5]
    while engine.tick(s).regions == 1:  # stop at the tick of the first split, before a child learns
        s = [0.1 if engine.pending_x_[1] < 0.5 else 0.9]
    tree = engine.tree_
    parent = tree.regions[0]
    children = [tree.regions[parent.left], tree.regions[parent.right]]
    assert parent.kga.action_value != 0.0
    expected = 0.0 if child_value == "zero" else parent.kga.action_value
    assert [c.kga.action_value for c in children] == [expected, expected]
    assert all(c.kga.errors == parent.kga.errors for c in children)  # errors are copied either way


@pytest.mark.parametrize("rule, decays", [("compounding", [0.9, 0.99, 0.9999]), ("constant", [0.9, 0.9, 0.9])])
def test_the_quality_decay_compounds_per_level_or_stays(monkeypatch, rule, decays):
    cuts = {}
    real = tree_module.find_cut
    engine = _step_engine(split_quality_decay=0.9, quality_decay_rule=rule, max_regions=8,
                          merge_tolerance=0.0)

    def recorded(*args):
        cut = real(*args)
        cuts[engine.tree_.next_id] = cut  # the first child's id of the split this cut makes
        return cut

    monkeypatch.setattr(tree_module, "find_cut", recorded)
    _run_steps(engine, 400, levels=(0.1, 0.2, 0.3, 0.45, 0.6, 0.7, 0.8, 0.9))
    regions = engine.tree_.regions
    assert max(r.depth for r in regions.values()) >= 3
    for r in (r for r in regions.values() if r.depth < 3):
        assert r.quality_decay == pytest.approx(decays[r.depth])
        if r.depth > 0:
            parent = regions[r.parent]
            first_child = min(parent.left, parent.right)
            # the children's threshold: their split's quality times the decay of the parent's level
            assert r.quality_threshold == pytest.approx(cuts[first_child].quality * decays[r.depth - 1])


def _trace_cap(cap_value: str) -> tuple[list[float], list[float], list[float]]:
    """m_max per tick, the chosen (= best, epsilon 0) value and the value just learnt, on a run that splits."""
    engine = CBLAEngine(n_sensors=1, n_actions=1, seed=4, model="linear", exploration="fixed", epsilon=0.0,
                        activation="sigmoid", cap_value=cap_value, split_threshold=25, split_quality=0.0,
                        mean_error_threshold=0.0, split_threshold_growth=1.0, sigmoid_b=0.3,
                        actions=[0.0, 0.25, 0.5, 0.75, 1.0])
    rng = np.random.default_rng(1)
    s = [0.2]
    caps, best, learnt = [], [], []
    for _ in range(300):
        r = engine.tick(s)
        caps.append(r.m_max)
        best.append(r.action_value)
        learnt.append(np.nan if r.error_region is None else engine.tree_.regions[r.error_region].kga.action_value)
        s = [0.2 + 0.6 * r.action[0] ** 2 + 0.05 * rng.normal()]
    assert engine.splits_ > 0
    return caps, best, learnt


def _expected_caps(values: list[float], lag: int) -> list[float]:
    """Eq. 3.7-3.9 then 3.6 over `values`, each cap used `lag` ticks after its value (defaults: W 15, nu 0.00015)."""
    rel = RelativeValue(window=15, sensitivity=0.00015)
    b = 0.3
    k = sigmoid_k({"sigmoid_k": None, "sigmoid_b": b, "sigmoid_c": 20.0, "sigmoid_d": 0.9})
    out, last = [], 0.0
    for v in values:
        if lag == 0 and not math.isnan(v):
            last = rel.update(v)
        out.append(output_cap(last, b, k))
        if lag == 1:
            last = rel.update(v)
    return out


def test_the_cap_follows_the_best_candidates_value_on_the_next_tick():
    caps, best, learnt = _trace_cap("best")
    assert caps == pytest.approx(_expected_caps(best, lag=1))
    assert caps != pytest.approx(_expected_caps(learnt, lag=0))


def test_the_learnt_cap_follows_the_value_just_learnt_on_the_same_tick():
    caps, best, learnt = _trace_cap("learnt")
    assert caps == pytest.approx(_expected_caps(learnt, lag=0))
    assert caps != pytest.approx(_expected_caps(best, lag=1))


def test_the_2015_score_of_a_group_by_hand():
    # labels 3, 5: mean 4, squared deviations 1 + 1 = 2, mean square (9 + 25) / 2 = 17; times the size 2
    assert normalised_variance(np.array([[3.0], [5.0]])) == pytest.approx(2 * 2 / 17)
    # two label dimensions are averaged: (2 / 17 + 0 / 1) / 2, times 2
    assert normalised_variance(np.array([[3.0, 1.0], [5.0, 1.0]])) == pytest.approx(2 * (2 / 17) / 2)
    assert normalised_variance(np.zeros((3, 1))) == 0.0  # the mean-square floor: no division by zero


def test_the_2015_random_cut_by_hand():
    # x = 0, 1, 2, 3 with labels 1, 1, 3, 5. The three possible cuts score
    #   {0} | {1, 2, 3}: 0 + 3 x 8 / (35 / 3) = 72 / 35 = 2.06
    #   {0, 1} | {2, 3}: 0 + 2 x 2 / 17 = 0.235      <- lowest
    #   {0, 1, 2} | {3}: 3 x (8 / 3) / (11 / 3) + 0 = 24 / 11 = 2.18
    # 50 draws of the 100-point grid over 0..3 miss its 33 points in [1, 2) with probability 0.67^50 ~ 2e-9.
    X = np.array([[0.0], [1.0], [2.0], [3.0]])
    Y = np.array([[1.0], [1.0], [3.0], [5.0]])
    cut = random_cut(X, Y, min_child=1, rng=np.random.default_rng(0))
    assert cut.dim == 0 and 1.0 < cut.value <= 2.0
    # eq. 3.5 of that cut: within-group squares 0 + 2 over the total 11 (labels about their mean 2.5)
    assert cut.relative_variance == pytest.approx(2 / 11)
    # a side must keep min_child exemplars: with 2, only the middle cut is allowed; with 3, none
    assert random_cut(X, Y, min_child=2, rng=np.random.default_rng(1)).relative_variance == pytest.approx(2 / 11)
    assert random_cut(X, Y, min_child=3, rng=np.random.default_rng(1)) is None


def test_the_engine_cuts_the_2015_way_when_asked(monkeypatch):
    calls = record_results(monkeypatch, tree_module, "random_cut")
    engine = CBLAEngine(n_sensors=1, n_actions=1, seed=0, model="linear", split_threshold=40, split_quality=0.0,
                        cut_search="random", activation="none")
    rng = np.random.default_rng(0)
    s = np.array([0.1])
    for _ in range(200):
        m = float(engine.tick(s).action[0])
        s = np.array([0.1 + (0.6 if m > 0.5 else 0.0) + 0.01 * rng.normal()])
    assert calls and engine.splits_ >= 1
    # the step at m = 0.5 is where the cut goes
    assert any(c.dim == 1 and abs(c.value - 0.5) < 0.05 for c in calls)
