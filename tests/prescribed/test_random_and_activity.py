"""Random activation frequencies over many seeded trials, and the cluster activity Gaussian."""

import math

import numpy as np
import pytest

from sculptor.graph import ClusterActivity
from sculptor.prescribed import ClusterActivityNode, PrescribedEngine, activation_probability
from tests.prescribed import testbed

IR_F = "c1.f0.ir_f"
QUIET = {IR_F: 0.0}


def activation_rate(engine: PrescribedEngine, period: float, ticks: int, inputs: dict) -> float:
    """Fraction of ticks at which the (1 s, no hold) random activation has the output on."""
    return float(np.mean([engine.tick(i * period, inputs) for i in range(ticks)]))


# Tolerance: 0.015 absolute over 20,000 ticks; the binomial standard deviation at
# p = 0.2 is 0.0028, so a correct engine fails this less than once in a million runs.
@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_random_activation_frequency_matches_its_probability(seed):
    engine = PrescribedEngine(testbed.light(probability=0.2), seed=seed)
    assert activation_rate(engine, 1.0, 20_000, QUIET) == pytest.approx(0.2, abs=0.015)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_slow_node_draws_once_for_every_check_it_spans(seed):
    # A Half-Fin ticks every 5 s; with one check per second it fires with 1 - 0.8^5 per tick.
    engine = PrescribedEngine(testbed.light(probability=0.2), seed=seed)
    assert activation_rate(engine, 5.0, 10_000, QUIET) == pytest.approx(1 - 0.8**5, abs=0.02)


@pytest.mark.parametrize(("neighbour", "expected"), [(0.0, 0.1), (1.0, 1 - 0.9 * 0.95)])
def test_cluster_probability_and_neighbour_activity(neighbour, expected):
    spec = testbed.light(probability=None, neighbours=("c1.f0.reflex_l",))
    engine = PrescribedEngine(spec, seed=7, activity="c1.activity")
    inputs = {**QUIET, "node:c1.activity": 0.1, "node:c1.f0.reflex_l": neighbour}
    assert activation_rate(engine, 1.0, 20_000, inputs) == pytest.approx(expected, abs=0.015)


def test_zero_probability_never_fires_and_one_always_fires():
    assert activation_rate(PrescribedEngine(testbed.light(probability=0.0), seed=1), 1.0, 2000, QUIET) == 0.0
    always = PrescribedEngine(testbed.light(probability=1.0), seed=1)
    levels = [always.tick(float(i), QUIET) for i in range(50)]
    assert levels == [0.0] + [1.0] * 49  # the first check is one interval after the first tick


def test_same_seed_same_trace_other_seed_other_trace():
    def trace(seed):
        engine = PrescribedEngine(testbed.light(probability=0.3), seed=seed)
        return [engine.tick(float(i), QUIET) for i in range(300)]

    assert trace(4) == trace(4)
    assert trace(4) != trace(5)


def test_rules_take_precedence_over_random_activation():
    engine = PrescribedEngine(testbed.light(probability=1.0), seed=1)
    engine.tick(0.0, QUIET)
    assert [engine.tick(float(i), {IR_F: 1500}) for i in range(1, 20)] == [1.0] * 19


def _activity(**overrides) -> ClusterActivity:
    counted = tuple(f"c1.out{i}" for i in range(9))
    fields = dict(name="c1.activity", cluster="c1", counted=counted, active_above=0.5,
                  peak=0.5, mean=4.5, sigma=0.9, clamp=(0.0, 0.5))
    return ClusterActivity(**{**fields, **overrides})


@pytest.mark.parametrize(
    ("n", "expected"),
    [
        (0, 0.5 * math.exp(-12.5)),  # (0 - 4.5)^2 / (2 * 0.81) = 12.5
        (3, 0.5 * math.exp(-2.25 / 1.62)),  # 0.124676...
        (4, 0.5 * math.exp(-0.25 / 1.62)),  # 0.42850...
        (5, 0.5 * math.exp(-0.25 / 1.62)),
        (9, 0.5 * math.exp(-12.5)),
    ],
)
def test_gaussian_probability_against_hand_computed_values(n, expected):
    node = ClusterActivityNode(_activity())
    levels = {name: (1.0 if i < n else 0.2) for i, name in enumerate(node.spec.counted)}
    assert node.update(levels) == pytest.approx(expected, rel=1e-12)
    assert node.count_ == n


def test_hand_computed_figures():
    assert activation_probability(4, 0.5, 4.5, 0.9, (0.0, 0.5)) == pytest.approx(0.428499, abs=1e-6)
    assert activation_probability(3, 0.5, 4.5, 0.9, (0.0, 0.5)) == pytest.approx(0.124676, abs=1e-6)


def test_clamp_and_threshold_are_strict():
    node = ClusterActivityNode(_activity(peak=0.9, clamp=(0.05, 0.5)))
    at_half = {name: 0.5 for name in node.spec.counted}  # exactly half is not above half
    assert node.update(at_half) == 0.05  # n = 0: exp(-12.5) * 0.9 clamped up to 0.05
    levels = {name: (0.51 if i < 4 else 0.0) for i, name in enumerate(node.spec.counted)}
    assert node.update(levels) == 0.5  # 0.9 * 0.857 clamped down to 0.5


def test_missing_counted_output_and_bad_sigma_are_clear_errors():
    node = ClusterActivityNode(_activity())
    with pytest.raises(ValueError, match="counts c1.out8"):
        node.update({f"c1.out{i}": 0.0 for i in range(8)})
    with pytest.raises(ValueError, match="'sigma'"):
        ClusterActivityNode(_activity(sigma=0.0))


def test_random_checks_missed_while_a_rule_acts_are_not_drawn_at_once():
    # p = 0.01 per check; a rule holds the output from 0 to 100 s. Drawing the 100 missed
    # checks at the release tick would fire with 1 - 0.99^101 = 0.64; the schedule keeps
    # running instead, so the release tick fires with 0.01. Over 200 seeds: expected 2
    # (Poisson), allowed 10 (exceeded with probability about 1e-5).
    fired = 0
    for seed in range(200):
        engine = PrescribedEngine(testbed.light(probability=0.01), seed=seed)
        for t in range(101):
            engine.tick(float(t), {IR_F: 1500.0})
        fired += engine.tick(101.0, {IR_F: 0.0}) == 1.0
    assert fired <= 10
