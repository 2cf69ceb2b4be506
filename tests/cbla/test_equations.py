"""Each equation of thesis chapter 3 against values computed by hand."""

import math

import numpy as np
import pytest

from sculptor.cbla.activation import IdleMode, RelativeValue, adaptive_epsilon, output_cap
from sculptor.cbla.kga import KGA, ValueRule
from sculptor.cbla.params import DEFAULTS, sigmoid_k
from sculptor.cbla.split import SortedDimension


def test_adaptive_epsilon_eq_3_1():
    # eps_max 0.4, eps_min 0.01, q_min -0.03, q_max 0.004:
    # m = (0.4 - 0.01) / (-0.03 - 0.004) = -11.470588..., b = 0.4 - m * (-0.03) = 0.0558823...
    args = (0.01, 0.4, -0.03, 0.004)
    assert adaptive_epsilon(-0.05, *args) == 0.4
    assert adaptive_epsilon(0.01, *args) == 0.01
    assert adaptive_epsilon(0.0, *args) == pytest.approx(0.0558823529, abs=1e-9)
    assert adaptive_epsilon(-0.01, *args) == pytest.approx(0.0558823529 + 0.1147058824, abs=1e-9)
    assert adaptive_epsilon(-0.03, *args) == pytest.approx(0.4)
    assert adaptive_epsilon(0.004, *args) == pytest.approx(0.01)


def test_output_cap_eq_3_6():
    # b = 0.01 -> a = ln(99) = 4.59512; k = 0.5, x = 4: 1 / (1 + 99 e^-2) = 0.069453
    assert output_cap(0.0, 0.01, 0.5) == pytest.approx(0.01)
    assert output_cap(4.0, 0.01, 0.5) == pytest.approx(1 / (1 + 99 * math.exp(-2.0)), abs=1e-12)
    assert output_cap(1e6, 0.01, 0.5) == pytest.approx(1.0)
    assert output_cap(-1e6, 0.01, 0.5) == 0.0


def test_sigmoid_k_from_c_and_d():
    # Light: b 0.01, d 0.9 at c 15: k = (ln 99 - ln(1/9)) / 15 = (4.59512 + 2.19722) / 15 = 0.452823
    p = dict(DEFAULTS, sigmoid_b=0.01, sigmoid_c=15.0, sigmoid_d=0.9)
    k = sigmoid_k(p)
    assert k == pytest.approx(0.4528227, abs=1e-6)
    assert output_cap(15.0, 0.01, k) == pytest.approx(0.9)
    assert sigmoid_k(dict(p, sigmoid_k=2.0)) == 2.0


def test_relative_action_value_eq_3_7_to_3_9():
    rv = RelativeValue(window=3, sensitivity=0.001)
    # no history: denominator is nu -> 0.1^2 / 0.001 = 10
    assert rv.update(0.1) == pytest.approx(10.0)
    # history [0.01]: 0.2^2 / 0.01 = 4
    assert rv.update(0.2) == pytest.approx(4.0)
    # history [0.01, 0.04]: mean 0.025 -> 0.3^2 / 0.025 = 3.6
    assert rv.update(0.3) == pytest.approx(3.6)
    # history [0.01, 0.04, 0.09]: mean 0.046667 -> 0.1^2 / 0.046667 = 0.214286
    assert rv.update(0.1) == pytest.approx(0.01 / (0.14 / 3))
    # window 3 drops 0.01: [0.04, 0.09, 0.01] mean 0.046667; q = 0.01 -> below nu floor? mean > nu
    assert rv.update(0.01) == pytest.approx(0.0001 / (0.14 / 3))
    # tiny history: the floor nu takes over
    rv2 = RelativeValue(window=2, sensitivity=0.5)
    rv2.update(0.1)
    assert rv2.update(0.2) == pytest.approx(0.04 / 0.5)


def test_kga_mean_error_meta_error_reward_action_value():
    kga = KGA(ValueRule(window=2, offset=3, smoothing=2))
    assert kga.errors == [1.0] * 5
    # errors ring after add(0.5): [1, 1, 1, 1, 0.5]; mean of last 2 = 0.75;
    # metaM = mean of errors[-5:-3] = [1, 1] -> 1.0; reward 0.25
    assert kga.add(0.5) == pytest.approx(0.25)
    assert kga.action_value == pytest.approx(0.25)
    # [1, 1, 1, 0.5, 0.3]: mean 0.4, metaM mean([1, 1]) = 1 -> 0.6; q = mean(0.25, 0.6)
    assert kga.add(0.3) == pytest.approx(0.6)
    assert kga.action_value == pytest.approx(0.425)
    # [1, 1, 0.5, 0.3, 0.2]: mean 0.25, metaM mean([1, 1]) -> 0.75
    kga.add(0.2)
    # [1, 0.5, 0.3, 0.2, 0.2]: mean 0.2, metaM mean([1, 0.5]) = 0.75 -> 0.55; q = mean(0.75, 0.55)
    assert kga.add(0.2) == pytest.approx(0.55)
    assert kga.action_value == pytest.approx(0.65)
    assert kga.mean_error == pytest.approx(0.2)
    child = kga.copy()
    assert child.errors == kga.errors and child.rewards == kga.rewards and child.errors is not kga.errors


def test_relative_variance_eq_3_5():
    # labels 0, 0, 10, 10 along x = 1..4: the cut between 2 and 3 separates them perfectly
    x = np.array([1.0, 2.0, 3.0, 4.0])
    z = np.array([0.0, 0.0, 10.0, 10.0])
    sd = SortedDimension(x, z, min_child=1)
    rel = sd.relative_variance(np.array([0, 1, 2]))
    # total SS = 4 * 25 = 100. cut after 0: left {0} SS 0, right {0,10,10} SS 66.667 -> 0.6667
    np.testing.assert_allclose(rel, [2 / 3, 0.0, 2 / 3])
    assert sd.cut_value(1) == 2.5
    # ties cannot be cut, and children need min_child exemplars
    x2 = np.array([1.0, 1.0, 2.0, 3.0, 4.0])
    assert SortedDimension(x2, np.zeros(5), min_child=1).positions.tolist() == [1, 2, 3]
    assert SortedDimension(x2, np.zeros(5), min_child=2).positions.tolist() == [1, 2]


def test_idle_mode_enter_exit_and_minimum_active_time():
    idle = IdleMode(enter=1.5, exit=20.0, min_active=3)
    assert [idle.update(0.5) for _ in range(4)] == [False, False, True, True]
    assert idle.update(25.0) is False          # the potential exceeds the exit threshold
    assert idle.update(0.1) is False           # change 24.9 > 20 and not yet active long enough
    assert idle.update(0.1) is False
    assert idle.update(0.1) is True            # third active tick below the enter threshold


def test_idle_mode_leaves_on_a_change_alone_only_with_a_lower_change_threshold():
    rises = [0.5, 0.5, 0.5, 0.5, 12.0]  # idle after 3 ticks, then a rise of 11.5 that stays under exit 20
    same = IdleMode(enter=1.5, exit=20.0, min_active=3, change=20.0)
    assert [same.update(p) for p in rises] == [False, False, True, True, True]
    lower = IdleMode(enter=1.5, exit=20.0, min_active=3, change=10.0)
    assert [lower.update(p) for p in rises] == [False, False, True, True, False]


def test_sigmoid_infinite_relative_value_is_finite_cap():
    assert math.isfinite(output_cap(1e308, 1e-5, 0.1))


def _step_plant_engine(**params):
    from sculptor.cbla import CBLAEngine

    e = CBLAEngine(n_sensors=1, seed=0, exploration="fixed", epsilon=1.0, **params)
    s = [0.5]
    counts = []
    for _ in range(120):
        r = e.tick(s)
        counts.append(r.regions)
        s = [0.1 if r.action[0] < 0.5 else 0.9]  # a step: a clean cut at m = 0.5
    return e, counts


def test_split_criteria_eq_3_3_and_3_4():
    # criterion 1: no split while N <= tau1 = 30; the exemplar count after tick t is t
    e, counts = _step_plant_engine(split_threshold=30, mean_error_threshold=0.0)
    first = counts.index(2)
    assert first == 31  # tick 31 adds exemplar 31 > 30 and splits before acting
    # the children inherit tau1 x growth
    e, _ = _step_plant_engine(split_threshold=30, split_threshold_growth=1.5, mean_error_threshold=0.0)
    assert {ri.split_threshold for ri in e.regions() if ri.depth == 1} == {45.0}
    # criterion 2: a mean error at or below tau2 never splits (errors here stay below 1.0)
    e, counts = _step_plant_engine(split_threshold=30, mean_error_threshold=1.0)
    assert max(counts) == 1
