"""LEDs and ambient light sensors: brighter LED -> higher reading, noisier; neighbours and room add."""

from __future__ import annotations

import numpy as np

from sculptor.backends.sim import parse_scenario
from sculptor.backends.sim.constants import LightConstants

from .conftest import make_backend, run


def _als(level: float, channel: str = "c1.l0.led", sensor: str = "c1.l0.als", scenario=None, seed: int = 3):
    backend = make_backend(scenario, seed=seed)
    _, r = run(backend, {channel: level}, until=20.0)
    return r[sensor][1:]  # the first reading was sampled before the level was applied


def test_reading_rises_with_led_level():
    means = [_als(u).mean() for u in np.linspace(0.0, 1.0, 6)]
    assert all(b > a + 50 for a, b in zip(means, means[1:])), means
    c = LightConstants()
    dark_room = c.dark + c.lux_gain * 40.0
    # full level adds the own-unit gain (3000 counts) on top of the room
    assert abs(means[-1] - (dark_room + c.own_gain)) < 60, means[-1]


def test_noise_grows_with_brightness():
    low, high = _als(0.05).std(), _als(1.0).std()
    assert high > 4 * low, (low, high)
    # the documented law: sigma = floor + slope * (S - dark)
    c = LightConstants()
    expected = c.noise_floor + c.noise_slope * (_als(1.0).mean() - c.dark)
    assert abs(high - expected) / expected < 0.15, (high, expected)


def test_neighbouring_light_and_room_add_light():
    alone = _als(0.0, sensor="c1.l1.als").mean()
    lit_by_neighbour = _als(1.0, channel="c1.l0.led", sensor="c1.l1.als").mean()
    own = _als(1.0, channel="c1.l1.led", sensor="c1.l1.als").mean()
    assert alone + 20 < lit_by_neighbour < alone + 0.2 * (own - alone), (alone, lit_by_neighbour, own)
    bright = parse_scenario("[ambient]\nlux = 300\n")
    assert _als(0.0, scenario=bright).mean() > alone + 5.0 * 250


def test_ambient_change_over_time():
    scenario = parse_scenario('[ambient]\nlux = 40\n[[ambient.change]]\nat = "10s"\nlux = 340\nover = "4s"\n')
    backend = make_backend(scenario)
    times, r = run(backend, {}, until=20.0)
    before, after = r["c1.l0.als"][times < 9.5].mean(), r["c1.l0.als"][times > 14.5].mean()
    assert abs((after - before) - 300 * LightConstants().lux_gain) < 40
    middle = r["c1.l0.als"][(times > 11.8) & (times < 12.2)].mean()
    assert before + 500 < middle < after - 500  # ramping, not a step


def test_readings_are_12_bit_counts():
    r = _als(1.0, scenario=parse_scenario("[ambient]\nlux = 400\n"))
    assert r.max() <= 4095 and np.all(r == np.rint(r))
