"""SMA controller: hand-computed steps of the C.1 model + PI, convergence and its three limits."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sculptor.drivers import SmaController, SmaControllerBank
from sculptor.graph import SmaLimits

D = math.exp(-0.22 * 0.05)
"""The exact step's decay over 0.05 s at k_cool 0.22 ..."""
H = (1 - D) / 0.22
"""... and its heating gain at k_heat 1: T <- D T + H u."""


def _at(temp: float, **params) -> SmaController:
    state = SmaController(**params).get_state()
    state["temp_"] = temp
    return SmaController.from_state(state)


def test_hand_computed_saturated_steps_from_cold():
    c = SmaController(max_level=1.0)
    # e = 1, kp*e = 12 -> clamped to max_level 1; T = D * 0 + H * 1
    assert c.step(1.0, 0.05) == 1.0
    assert c.temperature == pytest.approx(H, rel=1e-12)
    assert c.step(1.0, 0.05) == 1.0
    assert c.temperature == pytest.approx(H * D + H, rel=1e-12)
    assert c.get_state()["integral_"] == 0.0  # conditional integration while saturated


def test_hand_computed_unsaturated_pi_step():
    c = _at(0.99)
    # e = 0.01, integral = 0.0005, u = 12 * 0.01 + 0.0001 * 0.0005
    u = 12 * 0.01 + 0.0001 * 0.0005
    assert c.step(1.0, 0.05) == pytest.approx(u, rel=1e-12)
    assert c.temperature == pytest.approx(0.99 * D + H * u, rel=1e-12)
    assert c.get_state()["integral_"] == pytest.approx(0.0005, rel=1e-12)


def test_temperature_guard_caps_the_output_at_the_limit():
    c = _at(0.999, kp=1000.0)
    # kp*e = 1 would overheat; the guard allows (1 - D T) / H.
    guard = (1 - 0.999 * D) / H
    assert c.step(1.0, 0.05) == pytest.approx(guard, rel=1e-12)
    assert c.temperature == pytest.approx(1.0, rel=1e-12)
    assert c.temperature <= 1.0


@pytest.mark.parametrize("target", [0.25, 0.5, 0.8])
def test_converges_to_the_proportional_equilibrium(target):
    c = SmaController()
    for _ in range(int(20 / 0.05)):
        level = c.step(target, 0.05)
    # P dominates (ki is tiny): T settles at kp*T_d / (kp + k_cool) within 0.1 % after 20 s.
    assert c.temperature == pytest.approx(12 * target / 12.22, rel=1e-3)
    assert level == pytest.approx(0.22 * c.temperature, rel=1e-3)


def test_heats_from_cold_to_target_in_under_two_seconds_without_tripping():
    c = SmaController()
    t = 0.0
    while c.temperature < 0.95:
        c.step(1.0, 0.05)
        t += 0.05
    assert t < 2.0
    for _ in range(int(600 / 0.05)):  # hold the bend for ten minutes
        c.step(1.0, 0.05)
    assert c.get_state()["cooldown_left_"] == 0.0
    assert 0.98 <= c.temperature <= 1.0


def test_a_half_fin_swinging_every_five_seconds_never_trips_the_limiter():
    c = SmaController()
    for k in range(120):  # ten minutes of 0, 1, 0, 1 ... at the Half-Fin period
        for _ in range(100):
            c.step(float(k % 2), 0.05)
            assert c.get_state()["cooldown_left_"] == 0.0
    assert c.get_state()["boost_time_"] <= 2.0


def test_on_time_limiter_trips_when_the_model_heats_slowly():
    # A slow wire (k_heat 0.3) keeps the boost above k_cool/k_heat for longer than 2 s.
    c = SmaController(k_heat=0.3, k_cool=0.066, max_on_time=2.0, cooldown=10.0)
    dt = 0.05
    levels = np.array([c.step(1.0, dt) for _ in range(int(20 / dt))])
    boost = levels > 0.22 + 1e-9
    first_off = int(np.argmin(boost))
    assert first_off * dt == pytest.approx(2.0, abs=dt + 1e-9)
    zeros = levels[first_off:]
    cooled = int(np.argmax(zeros > 0))
    assert cooled * dt >= 10.0 - 1e-9
    assert np.all(zeros[:cooled] == 0.0)


def test_output_never_exceeds_the_declared_max_level():
    c = SmaController(max_level=0.6)
    levels = [c.step(1.0, 0.05) for _ in range(100)]
    assert max(levels) == 0.6


def test_from_params_takes_the_stricter_max_level_and_the_wire_limits():
    params = [{"k_heat": 1.0, "k_cool": 0.22, "kp": 12.0, "ki": 0.0001, "max_level": 0.9}] * 2
    limits = [SmaLimits(max_on_time=1.5, cooldown=8.0, max_level=0.5, min_period=5.0),
              SmaLimits(max_on_time=2.0, cooldown=10.0, max_level=1.0, min_period=5.0)]
    bank = SmaControllerBank.from_params(params, limits)
    assert list(bank.max_level) == [0.5, 0.9]
    assert list(bank.max_on_time) == [1.5, 2.0]
    assert list(bank.cooldown) == [8.0, 10.0]


def test_bad_parameters_are_clear_errors():
    with pytest.raises(ValueError, match="'max_level'"):
        SmaController(max_level=1.5)
    with pytest.raises(ValueError, match="'k_cool'"):
        SmaController(k_cool=0.0)


@pytest.mark.parametrize("k_cool,dt", [(0.22, 5.0), (50.0, 1.0), (1e6, 0.02)])
def test_long_steps_and_fast_cooling_stay_stable_and_within_the_limit(k_cool, dt):
    """The exact step holds for any k_cool * dt (Euler's T += (k_heat u - k_cool T) dt diverged at >= 1)."""
    c = SmaController(k_heat=k_cool / 0.22, k_cool=k_cool, max_on_time=1e3, cooldown=3e3)  # the model, not the limiter
    temps = []
    for k in range(200):
        c.step(float(k // 20 % 2), dt)
        temps.append(c.temperature)
    assert all(0.0 <= t <= 1.0 for t in temps)
    assert max(temps) > 0.9 and min(temps[20:]) < 0.1  # it still heats and cools


def test_bank_state_round_trip_continues_bit_for_bit():
    bank = SmaControllerBank([1.0, 0.5, 0.8], k_heat=[1.0, 0.3, 1.0], k_cool=[0.22, 0.066, 0.22])
    rng = np.random.default_rng(1)
    for _ in range(100):
        bank.step(rng.random(3), 0.05)
    meta, arrays = bank.get_state()
    copy = SmaControllerBank.from_state(meta, arrays)
    for _ in range(200):
        targets = rng.random(3)
        assert np.array_equal(bank.step(targets, 0.05), copy.step(targets, 0.05))
    assert np.array_equal(bank.temperatures, copy.temperatures)


def test_from_state_refuses_another_kind():
    meta, arrays = SmaControllerBank([1.0]).get_state()
    with pytest.raises(ValueError, match="cannot be loaded"):
        SmaControllerBank.from_state({**meta, "kind": "led_driver_bank"}, arrays)


def test_short_boosts_with_short_gaps_cannot_add_up():
    # A slow wire boosts for 1.5 s, rests 0.2 s, again and again: no single run is
    # over 2 s, but the budget (2 s, draining 2 s per 10 s) still caps the total.
    c = SmaController(k_heat=0.3, k_cool=0.066, max_on_time=2.0, cooldown=10.0)
    dt, boost = 0.05, 0.0
    for _ in range(40):
        for target, seconds in ((1.0, 1.5), (0.0, 0.2)):
            for _ in range(round(seconds / dt)):
                boost += dt * (c.step(target, dt) > 0.22 + 1e-9)
    window = 40 * 1.7
    assert boost <= (2.0 + 0.2 * window) / 1.2 + dt  # bound derived in docs/drivers.md
    assert boost < 0.5 * 40 * 1.5  # the consecutive-run limit alone would allow 60 s


def _windows_without_trip_respect_the_duty(dts, boosting, tripped, max_on_time, cooldown):
    """Boost time X in any window W with no trip obeys X <= (C + r W) / (1 + r) (r = C / cooldown)."""
    r = max_on_time / cooldown
    t = np.concatenate([[0.0], np.cumsum(dts)])
    x = np.concatenate([[0.0], np.cumsum(dts * boosting)])
    trips = np.concatenate([[0], np.cumsum(tripped)])
    width, boost = t[None, :] - t[:, None], x[None, :] - x[:, None]
    clean = (trips[None, :] - trips[:, None] == 0) & (width > 0)
    bound = (max_on_time + r * width) / (1 + r) + 1e-9
    return bool(np.all(~clean | (boost <= bound)))


@settings(max_examples=150, deadline=None)
@given(
    max_level=st.floats(0.05, 1.0),
    k_heat=st.floats(0.1, 5.0),
    k_cool=st.floats(0.01, 1.0),
    kp=st.floats(0.0, 100.0),
    ki=st.floats(0.0, 1.0),
    steps=st.lists(
        st.tuples(st.floats(-1.0, 3.0) | st.just(float("nan")), st.floats(0.005, 0.5), st.integers(1, 60)),
        min_size=1,
        max_size=20,
    ),
)
def test_modelled_wire_never_exceeds_its_limits_under_any_targets(max_level, k_heat, k_cool, kp, ki, steps):
    bank = SmaControllerBank([max_level], k_heat, k_cool, kp, ki, max_on_time=2.0, cooldown=10.0)
    run = cooldown_left = 0.0
    dts, boosting, tripped = [], [], []
    for target, dt, repeat in steps:
        for _ in range(repeat):
            level = float(bank.step([target], dt)[0])
            assert 0.0 <= level <= max_level
            assert 0.0 <= bank.temp_[0] <= 1.0 + 1e-12
            trip = cooldown_left <= 1e-9 and bank.cooldown_left_[0] > 0
            if cooldown_left > 1e-9:
                assert level == 0.0  # the cool-down is honoured
                cooldown_left -= dt
            boost = level > bank.continuous_level_[0]
            run = run + dt if boost else 0.0
            assert run <= 2.0 + 1e-9  # no boost longer than max_on_time in a row
            if trip:
                assert level == 0.0
                cooldown_left, run = 10.0, 0.0
            dts.append(dt), boosting.append(boost), tripped.append(trip)
    assert _windows_without_trip_respect_the_duty(np.array(dts), np.array(boosting), np.array(tripped), 2.0, 10.0)
