"""SMA wires: full power passes the limit in about 2 s, cooling takes about 10 s, heat goes with power squared."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sculptor.backends.sim.constants import SmaConstants
from sculptor.backends.sim.sculpture import SmaSpec
from sculptor.backends.sim.sma import SmaWires, continuous_level, thermal_constants

from .conftest import make_backend, run

C = SmaConstants()


def _drive(levels: list[float], seconds: float, dt: float = 0.01, wires: SmaWires | None = None) -> tuple[SmaWires, np.ndarray]:
    wires = wires or SmaWires([SmaSpec()] * len(levels), C)
    level = np.array(levels + [0.0])
    trace = []
    for _ in range(round(seconds / dt)):
        wires.advance(level, dt)
        trace.append(wires.theta[:-1].copy())
    return wires, np.array(trace)


def test_full_power_passes_the_limit_in_about_two_seconds():
    _, trace = _drive([1.0], 4.0)
    crossing = (np.argmax(trace[:, 0] > C.limit) + 1) * 0.01
    assert 1.9 <= crossing <= 2.1, crossing


def test_cooling_from_the_limit_takes_about_ten_seconds():
    wires, _ = _drive([1.0], 2.0)
    wires.theta[:] = C.limit
    _, trace = _drive([0.0], 15.0, wires=wires)
    rest = (np.argmax(trace[:, 0] < C.rest_fraction * C.limit) + 1) * 0.01
    assert 9.5 <= rest <= 10.5, rest


def test_heating_goes_with_power_squared():
    _, trace = _drive([1.0, 0.5, 0.25], 60.0, dt=0.1)
    full, half, quarter = trace[-1]
    assert half / full == pytest.approx(0.25, rel=1e-6)
    assert quarter / full == pytest.approx(1 / 16, rel=1e-6)


def test_continuous_level_holds_exactly_at_the_limit():
    x_c = continuous_level(SmaSpec(), C)
    assert 0.6 < x_c < 0.72
    _, trace = _drive([x_c, x_c + 0.03], 120.0, dt=0.1)
    assert trace[:, 0].max() <= C.limit + 1e-9
    assert trace[-1, 1] > C.limit


def test_exact_step_does_not_depend_on_step_size():
    _, fine = _drive([0.8], 5.0, dt=0.001)
    _, coarse = _drive([0.8], 5.0, dt=0.25)
    assert fine[-1, 0] == pytest.approx(coarse[-1, 0], rel=1e-9)


def test_constants_follow_the_declared_limits():
    k_heat, k_cool = thermal_constants(SmaSpec(max_on_time=3.0, cooldown=20.0), C)
    assert k_cool == pytest.approx(math.log(20) / 20.0)
    assert (k_heat / k_cool) * (1 - math.exp(-k_cool * 3.0)) == pytest.approx(C.limit)
    with pytest.raises(ValueError, match="positive"):
        thermal_constants(SmaSpec(max_on_time=0.0), C)


def test_contraction_follows_temperature():
    wires, trace = _drive([1.0, 0.0], 2.0)
    assert wires.bend[0] > 0.95 and wires.bend[1] == 0.0
    assert wires.bend[-1] == 0.0  # the phantom wire never moves


def test_the_physics_reports_a_wire_over_its_limit_once_each_way():
    # past the board: the physics' own check, with a wire held at full power for 3 s
    backend = make_backend()
    physics = backend.sculpture
    wire = physics.wire_names.index("c1.f0.sma_l")
    events = []
    for k in range(1, 200):
        t = k * 0.05
        physics.advance(t)
        physics.sma_level[wire] = 1.0 if t <= 3.0 else 0.0
        events += physics.take_events()
    faults = [(e.source, e.detail["reason"]) for e in events]
    assert faults == [("c1.f0.sma_l", "sma wire above its continuous limit"),
                      ("c1.f0.sma_l", "sma wire back under its limit")]
    assert backend.sma_peaks()["c1.f0.sma_l"] > C.limit
    assert backend.sma_peaks()["c1.f0.sma_r"] == 0.0


def test_the_simulated_board_limits_a_wire_driven_at_full_power_forever():
    # the wire's declared 2 s on and 10 s cool-down, applied as its board applies them
    backend = make_backend()
    events, levels = [], []
    for k in range(1, 600):
        t = k * 0.05
        events += backend.exchange("c1", {"c1.f0.sma_l": 1.0}, t).events
        levels.append(float(backend.sculpture.sma_level[backend.sculpture.wire_names.index("c1.f0.sma_l")]))
    on = np.flatnonzero(levels)
    cuts = [e for e in events if e.kind == "board"]
    assert len(cuts) == 3 and all(e.detail == {"condition": "limited"} for e in cuts)  # one per on-period cut
    first = on[on < 100]  # the first on-period: under 2 s of 50 ms exchanges ...
    rest = (on[len(first)] - first[-1] - 1) * 0.05
    assert len(first) == 39 and rest >= len(first) * 0.05 * 10 / 2  # ... then the rest it earned at 10 s per 2 s
    # from cold the wire stays under its limit; after a cool-down to 5 % of it, a full period may pass
    # the limit by at most that 5 % (the board counts on-time, not the heat left in the wire)
    assert backend.sma_peaks()["c1.f0.sma_l"] < C.limit * (1 + C.rest_fraction)
