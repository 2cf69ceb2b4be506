"""IR proximity: the Sharp GP2Y0A21-like curve, the beam, visitors approaching, objects placed."""

from __future__ import annotations

import numpy as np
import pytest

from sculptor.backends.sim import parse_scenario
from sculptor.backends.sim.constants import IrConstants
from sculptor.backends.sim.ir import IrSensors, ir_counts

from .conftest import make_backend, run

C = IrConstants()


@pytest.mark.parametrize(("cm", "volts"), [(10, 2.3), (20, 1.3), (30, 0.92), (50, 0.6), (80, 0.4)])
def test_curve_matches_the_datasheet(cm, volts):
    # GP2Y0A21YK datasheet typical output (V) read off its distance curve; 12-bit at 3.3 V
    counts = float(ir_counts(cm / 100.0, C))
    assert counts == pytest.approx(volts / 3.3 * 4095, rel=0.1)


def test_curve_falls_with_distance_beyond_the_peak_and_inside_it():
    d = np.linspace(C.peak_distance, 1.5, 200)
    assert np.all(np.diff(ir_counts(d, C)) < 0)
    assert ir_counts(0.02, C) < ir_counts(C.peak_distance, C)


def test_beam_sees_only_targets_in_its_cone():
    sensors = IrSensors(np.array([[0.0, 0.0]]), np.array([[0.0, -1.0]]), C)
    ahead = sensors.distance(np.array([[0.0, -0.5]]), np.array([0.05]))
    aside = sensors.distance(np.array([[0.5, -0.5]]), np.array([0.05]))
    behind = sensors.distance(np.array([[0.0, 0.5]]), np.array([0.05]))
    assert ahead[0] == pytest.approx(0.45)
    assert aside[0] == behind[0] == C.background
    # the nearest of two targets wins
    two = sensors.distance(np.array([[0.0, -0.8], [0.02, -0.3]]), np.array([0.2, 0.05]))
    assert two[0] == pytest.approx(np.hypot(0.02, 0.3) - 0.05)


def test_counts_rise_as_a_visitor_approaches():
    scenario = parse_scenario(
        '[[visitor]]\npath = [{at = 0, near = "c1.f1.ir_f", distance = 1.2}, {at = 20, near = "c1.f1.ir_f", distance = 0.1}]\n'
    )
    times, r = run(make_backend(scenario), {}, until=20.0)
    seconds = [r["c1.f1.ir_f"][(times > s - 1) & (times <= s)].mean() for s in (4, 8, 12, 16, 20)]
    assert all(b > a for a, b in zip(seconds, seconds[1:])), seconds
    assert r["c1.f1.ir_f"][-1] == pytest.approx(float(ir_counts(0.1, C)), rel=0.05)
    # the visitor's path ends at 20 s: the sensor sees the background again
    _, later = run(make_backend(scenario), {}, until=22.0)
    assert later["c1.f1.ir_f"][-5:].mean() < 400


def test_object_in_front_of_a_sensor_for_its_window_only():
    scenario = parse_scenario('[[object]]\nin_front_of = "c1.f2.ir_s"\nfrom = "3s"\nuntil = "5s"\n')
    times, r = run(make_backend(scenario), {}, until=7.0)
    inside = (times >= 3.0) & (times < 5.0)
    assert r["c1.f2.ir_s"][inside].min() > 1000  # the test bed's trigger threshold
    assert r["c1.f2.ir_s"][~inside].max() < 500
    assert r["c1.f0.ir_s"].max() < 500  # another sensor does not see it


def test_noise_stays_within_the_documented_spread():
    _, r = run(make_backend(), {}, until=20.0)
    background = float(ir_counts(C.background, C))
    assert r["c1.f0.ir_f"].mean() == pytest.approx(background, abs=2)
    assert r["c1.f0.ir_f"].std() == pytest.approx(C.noise_floor + C.noise_slope * background, rel=0.15)


def test_shaken_fronds_flick_into_the_scout_beam_only():
    _, quiet = run(make_backend(seed=8), {}, until=30.0)
    _, shaken = run(make_backend(seed=8), {"c1.f0.motor": 1.0}, until=30.0)
    scout, fin_ir = shaken["c1.f0.ir_s"][1:], shaken["c1.f0.ir_f"][1:]
    flicks = scout > 600
    # a frond tip is in the beam about frond_flutter of the time at full level
    assert abs(flicks.mean() - C.frond_flutter) < 0.06
    assert scout[flicks].mean() == pytest.approx(float(ir_counts(C.frond_distance, C)), rel=0.05)
    assert scout.max() < 1000  # fronds never cross the test bed's trigger threshold
    assert scout.mean() > quiet["c1.f0.ir_s"].mean() + 100
    assert fin_ir.max() < 500 and shaken["c1.f1.ir_s"].max() < 500  # the Fin IR and other units see nothing
