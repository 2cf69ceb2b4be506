"""A node's sensor vector at tick t+1 reflects its action at tick t (docs/runtime.md "I/O cycle").

Readings lag one exchange, on the boards and in the sim; the runtime's I/O
rate and its skipping of the sample read before an action applied make up
for it. Seeded, on the simulated sculpture: a 50 ms Light node (one sample
per tick, its LED written directly, the thesis 5.1 set-up) exploring random
duty cycles. Stated thresholds: the correlation between its action at tick
t and its light reading at tick t+1 is at least 0.95 (measured 0.99; the
noise grows with brightness), and at least 0.2 above that at lag 2 (which
only shows how alike consecutive actions are, measured 0.60-0.73).
"""

from __future__ import annotations

import numpy as np
import pytest

from sculptor.backends.sim import SimBackend
from sculptor.lang import compile_source
from sculptor.runtime import ListSink, simulate

LIGHT = """
sculpture "lag"
board teensy { serial = "1"  protocol = 1 }
ambient_light als { pin = "A0"  range = 0..4095  position = (0, 0, 1) }
high_power_led led { pin = "pwm0"  position = (0, 0.1, 1) }
node light : light {
    output = led
    inputs = [als]
    period = 50 ms
    samples = 1
    cbla { model = linear  actions = range(0, 1, count = 100)  activation = none }
}
"""


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_next_sensor_vector_reflects_the_previous_action(seed):
    result = compile_source(LIGHT)
    assert not result.diagnostics, result.diagnostics
    sink = ListSink()
    summary = simulate(result.graph, SimBackend(), duration=60.0, seed=seed, sink=sink)
    assert summary.io_period <= 0.05 / 2  # at least two exchanges per tick
    action = np.array([r.output for r in sink.records])
    light = np.array([r.sensors[0] for r in sink.records])
    lag1 = np.corrcoef(action[:-1], light[1:])[0, 1]
    lag2 = np.corrcoef(action[:-2], light[2:])[0, 1]
    assert lag1 >= 0.95
    assert lag1 - lag2 >= 0.2
