"""LED driver against hand-computed (C.15) steps, convergence, clamps and its bank."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sculptor.drivers import LedDriver, LedDriverBank
from sculptor.drivers.led import SEED_LEVEL, STEP_PERIOD


def _at(level: float, rate: float = 0.05) -> LedDriver:
    """A driver that is at `level` now."""
    state = LedDriver(rate).get_state()
    state["levels_"] = level
    return LedDriver.from_state(state)


def test_hand_computed_steps_up_from_dark():
    d = LedDriver(rate=0.05)
    assert d.step(1.0, STEP_PERIOD) == pytest.approx(1e-5, rel=1e-12)  # first case of C.15
    assert d.step(1.0, STEP_PERIOD) == pytest.approx(1.05e-5, rel=1e-12)
    assert d.step(1.0, STEP_PERIOD) == pytest.approx(1.1025e-5, rel=1e-12)


def test_hand_computed_step_down_and_reflex_rate():
    d = _at(0.5, rate=0.1)
    assert d.step(0.2, STEP_PERIOD) == pytest.approx(0.45, rel=1e-12)
    assert d.step(0.2, STEP_PERIOD) == pytest.approx(0.405, rel=1e-12)


def test_step_scales_with_dt():
    one = _at(0.1, rate=0.05)
    two = _at(0.1, rate=0.05)
    one.step(1.0, 2 * STEP_PERIOD)
    two.step(1.0, STEP_PERIOD)
    two.step(1.0, STEP_PERIOD)
    assert one.level == pytest.approx(two.level, rel=1e-12)
    assert one.level == pytest.approx(0.1 * 1.05**2, rel=1e-12)


def test_never_overshoots_the_target():
    d = _at(0.99, rate=0.05)
    assert d.step(1.0, STEP_PERIOD) == 1.0
    assert d.step(1.0, STEP_PERIOD) == 1.0  # stays, no oscillation around the target
    d2 = _at(0.301, rate=0.05)
    assert d2.step(0.3, STEP_PERIOD) == 0.3


def test_converges_in_the_hand_computed_number_of_steps_and_reaches_zero():
    d = LedDriver(rate=0.05)
    target = 0.7
    levels = [d.step(target, STEP_PERIOD) for _ in range(400)]
    # 1 seeding step, then growth by 1.05 until 0.7 is reached.
    expected = 1 + math.ceil(math.log(target / SEED_LEVEL) / math.log(1.05))
    assert levels.index(target) + 1 == expected
    assert all(b >= a for a, b in zip(levels, levels[1:]))
    down = [d.step(0.0, STEP_PERIOD) for _ in range(400)]
    assert down[-1] == 0.0  # C.15 alone would only approach 0
    expected_down = math.ceil(math.log(SEED_LEVEL / target) / math.log(0.95))
    assert down.index(0.0) + 1 == expected_down


def test_targets_are_clipped_and_nan_is_off():
    d = _at(0.95, rate=0.1)
    for _ in range(10):
        assert d.step(3.0, STEP_PERIOD) <= 1.0
    assert d.level == 1.0
    for _ in range(200):
        d.step(float("nan"), STEP_PERIOD)
    assert d.level == 0.0


def test_bank_matches_independent_scalar_drivers():
    rates = [0.05, 0.1, 0.05, 0.1]
    bank = LedDriverBank(rates)
    singles = [LedDriver(r) for r in rates]
    rng = np.random.default_rng(3)
    for _ in range(300):
        targets = rng.random(4) * (rng.random(4) > 0.3)
        dt = float(rng.choice([0.02, 0.05, 0.1]))
        levels = bank.step(targets, dt)
        assert list(levels) == [s.step(t, dt) for s, t in zip(singles, targets)]


def test_state_round_trip_continues_bit_for_bit():
    bank = LedDriverBank([0.05, 0.1])
    for _ in range(30):
        bank.step([1.0, 0.4], 0.05)
    meta, arrays = bank.get_state()
    copy = LedDriverBank.from_state(meta, arrays)
    for _ in range(30):
        assert np.array_equal(bank.step([0.2, 1.0], 0.05), copy.step([0.2, 1.0], 0.05))


def test_scalar_state_is_plain_floats_and_refuses_gaps():
    d = _at(0.3, rate=0.1)
    assert d.get_state() == {"rates": 0.1, "step_period": STEP_PERIOD, "levels_": 0.3}
    assert d.rate == 0.1
    with pytest.raises(ValueError, match="lacks levels_"):
        LedDriver.from_state({"rates": 0.1, "step_period": STEP_PERIOD})


def test_levels_view_is_read_only():
    bank = LedDriverBank([0.05])
    with pytest.raises(ValueError):
        bank.levels[0] = 1.0


@pytest.mark.parametrize("rate", [0.0, 1.0, -0.1, float("nan")])
def test_bad_rate_names_the_parameter(rate):
    with pytest.raises(ValueError, match="'rate'"):
        LedDriver(rate)


def test_bad_dt_and_bad_target_shape_are_clear_errors():
    bank = LedDriverBank([0.05, 0.1])
    with pytest.raises(ValueError, match="dt"):
        bank.step([1.0, 1.0], 0.0)
    with pytest.raises(ValueError, match="expected 2 driver targets"):
        bank.step([1.0], 0.05)


@settings(max_examples=200, deadline=None)
@given(
    rate=st.floats(0.01, 0.5),
    start=st.floats(0.0, 1.0),
    steps=st.lists(st.tuples(st.floats(-1.0, 2.0) | st.just(float("nan")), st.floats(0.001, 0.5)), max_size=50),
)
def test_each_step_moves_toward_the_clipped_target(rate, start, steps):
    d = _at(start, rate=rate)
    for target, dt in steps:
        before = d.level
        after = d.step(target, dt)
        goal = 0.0 if math.isnan(target) else min(max(target, 0.0), 1.0)
        assert 0.0 <= after <= 1.0
        if before == 0.0 or after < SEED_LEVEL:
            continue  # the seed and snap cases of C.15 (tested above)
        assert min(before, goal) <= after <= max(before, goal)
