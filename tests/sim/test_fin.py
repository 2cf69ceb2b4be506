"""Fins and accelerometers: the bend tilts gravity; motors and touches shake it."""

from __future__ import annotations

import numpy as np

from sculptor.backends.sim import parse_scenario
from sculptor.backends.sim.constants import FinConstants

from .conftest import make_backend, run

AXES = ("c1.f0.acc.x", "c1.f0.acc.y", "c1.f0.acc.z")


def _fin(outputs: dict[str, float], scenario=None, seconds: float = 8.0, last: int = 40):
    _, r = run(make_backend(scenario, seed=5), outputs, until=seconds)
    # the last ``last`` samples (2 s by default, after the wires have settled)
    return np.array([r[a][-last:] for a in AXES])


def test_at_rest_reads_gravity_through_the_rest_tilt():
    x, y, z = _fin({}).mean(axis=1)
    assert abs(np.sqrt(x * x + y * y + z * z) - 1.0) < 0.01
    assert -0.35 < x < -0.05 and z > 0.9


def test_both_wires_pitch_the_fin_and_one_wire_rolls_it():
    # full power for 1.9 s: the wires bend before the board's 2 s on-time cuts them
    rest = _fin({}, seconds=1.9, last=6).mean(axis=1)
    both = _fin({"c1.f0.sma_l": 1.0, "c1.f0.sma_r": 1.0}, seconds=1.9, last=6).mean(axis=1)
    left = _fin({"c1.f0.sma_l": 1.0}, seconds=1.9, last=6).mean(axis=1)
    right = _fin({"c1.f0.sma_r": 1.0}, seconds=1.9, last=6).mean(axis=1)
    assert both[0] < rest[0] - 0.3  # pitched down: x more negative
    assert abs(both[1] - rest[1]) < 0.03  # no roll
    assert left[1] < rest[1] - 0.2 < rest[1] + 0.2 < right[1]  # rolls opposite ways


def test_motor_shakes_its_own_fin_more_than_a_neighbour():
    quiet = _fin({})[0].std()
    shaken = _fin({"c1.f0.motor": 1.0})[0].std()
    assert quiet < 0.02 and shaken > 10 * quiet
    _, r = run(make_backend(seed=5), {"c1.f0.motor": 1.0}, until=4.0)
    neighbour = r["c1.f1.acc.x"].std()
    assert 2 * quiet < neighbour < shaken / 3


def test_touch_shakes_the_fin_only_while_touching():
    scenario = parse_scenario('[[touch]]\nfin = "c1.f0"\nfrom = "2s"\nuntil = "4s"\n')
    times, r = run(make_backend(scenario), {}, until=6.0)
    during = r["c1.f0.acc.x"][(times >= 2.0) & (times < 4.0)].std()
    after = r["c1.f0.acc.x"][times >= 4.0].std()
    assert during > 0.5 * FinConstants().touch_strength and after < 0.02


def test_readings_are_quantised_to_the_sensor_lsb():
    values = _fin({"c1.f0.motor": 1.0}).ravel()
    counts = values / FinConstants().lsb
    assert np.allclose(counts, np.rint(counts), atol=1e-6)
