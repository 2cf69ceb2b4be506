"""Properties of the physics under arbitrary drive: readings stay in range, safe levels keep wires safe."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from sculptor.backends.sim.constants import ADC_MAX, FinConstants, SmaConstants
from sculptor.backends.sim.generate import generated_testbed
from sculptor.backends.sim.sculpture import SmaSpec
from sculptor.backends.sim.sma import continuous_level

from .conftest import make_backend

OUTPUTS = [d.channels[0] for d in generated_testbed(1).devices if d.is_output]
WIRES = [c for c in OUTPUTS if ".sma_" in c]
X_C = continuous_level(SmaSpec(), SmaConstants())

levels = st.one_of(st.floats(0.0, 1.0), st.floats(-5, 5), st.just(float("nan")))
steps = st.lists(st.tuples(st.floats(0.01, 3.0), st.dictionaries(st.sampled_from(OUTPUTS), levels, max_size=8)),
                 min_size=1, max_size=40)


@settings(max_examples=60, deadline=None)
@given(steps, st.integers(0, 2**32 - 1))
def test_readings_always_in_the_devices_ranges(drive, seed):
    backend = make_backend(seed=seed)
    t = 0.0
    for dt, outputs in drive:
        t += dt
        for channel, value in backend.exchange("c1", outputs, t).values.items():
            assert math.isfinite(value)
            if ".acc." in channel:
                assert abs(value) <= FinConstants().full_scale
            else:
                assert 0.0 <= value <= ADC_MAX and value == round(value)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0.01, 5.0), st.lists(st.floats(0.0, X_C), min_size=len(WIRES), max_size=len(WIRES))),
                min_size=1, max_size=40))
def test_levels_at_or_below_the_continuous_level_never_overheat(drive):
    backend = make_backend()
    t = 0.0
    for dt, wire_levels in drive:
        t += dt
        reading = backend.exchange("c1", dict(zip(WIRES, wire_levels)), t)
        assert not [e for e in reading.events if e.source in WIRES]
    assert max(backend.sma_peaks().values()) <= SmaConstants().limit + 1e-9
