"""The tick-batch codec between the recorder and its writer process round-trips every field."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sculptor.record import wire

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
maybe = lambda s: st.none() | s  # noqa: E731
vector = maybe(st.lists(finite, max_size=5))

record = st.fixed_dictionaries({
    "time": finite, "node": st.sampled_from(["a", "b.c"]), "engine": maybe(st.sampled_from(["cbla", "prescribed"])),
    "sensors": vector, "output": maybe(finite), "prediction": vector, "error": maybe(finite),
    "region": maybe(st.integers(0, 1000)), "regions": maybe(st.integers(1, 1000)), "action_value": maybe(finite),
    "best_action": maybe(finite), "epsilon": maybe(finite), "explored": maybe(st.booleans()),
    "relative_action_value": maybe(finite), "m_max": maybe(finite), "idle": maybe(st.booleans()),
})


@settings(max_examples=60, deadline=None)
@given(st.lists(record, min_size=1, max_size=20))
def test_round_trip(records):
    cols = wire.batch_columns(records)
    times, nodes, engines, scalars, sensors, predictions = wire.decode_ticks(
        wire.encode_ticks(cols, list(range(len(records))), [7] * len(records)))
    assert times == [r["time"] for r in records]
    assert nodes == list(range(len(records))) and engines == [7] * len(records)
    for name, column in zip(wire.scalar_names(), scalars):
        expected = [None if r[name] is None else (int(r[name]) if isinstance(r[name], (bool, int)) else r[name])
                    for r in records]
        assert column == expected, name
    assert sensors == [r["sensors"] for r in records]
    assert predictions == [r["prediction"] for r in records]


def test_numpy_values_and_vector_outputs():
    records = [{"time": np.float64(1.5), "node": "a", "engine": "cbla", "sensors": np.array([[0.25, 0.5]]),
                "output": np.array([0.2, 0.4]), "prediction": np.array([0.1]), "region": np.int64(3)},
               {"time": 2.0, "node": "a", "engine": "cbla", "sensors": [1.0], "output": 0.5}]
    _, _, _, scalars, sensors, predictions = wire.decode_ticks(wire.encode_ticks(wire.batch_columns(records), [1, 1], [1, 1]))
    s = dict(zip(wire.scalar_names(), scalars))
    assert s["output"] == pytest.approx([0.3, 0.5]) and s["region"] == [3, None]
    assert sensors == [[0.25, 0.5], [1.0]] and predictions == [[0.1], None]
