"""SimBackend against a small sculpture: the Backend protocol, determinism, bad calls."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from sculptor.backends.sim import SimBackend, SimDevice, SimSculpture, parse_scenario
from sculptor.contracts.backend import Backend, BatchBackend, BatchReading, BoardReading

from .conftest import make_backend, run

SCENARIO = parse_scenario(
    '[[visitor]]\npath = [{at = 0, x = 0.0, y = -2.0}, {at = 30, near = "c2.f1.ir_f", distance = 0.2}]\n'
    '[[touch]]\nfin = "c1.f0"\nfrom = 5\nuntil = 8\n'
)


def _trace_hash(seed: int) -> str:
    backend = make_backend(SCENARIO, seed=seed, clusters=2)
    h = hashlib.sha256()
    for k in range(1, 301):
        t = k * 0.1
        for board in ("c1", "c2"):
            level = (k % 17) / 16
            outputs = {f"{board}.f0.sma_l": level, f"{board}.l0.led": 1 - level, f"{board}.f1.motor": level}
            h.update(json.dumps(backend.exchange(board, outputs, t).values, sort_keys=True).encode())
    return h.hexdigest()


def test_is_a_backend_and_reads_every_input_of_a_board(backend):
    assert isinstance(backend, Backend)
    reading = backend.exchange("c1", {}, 0.1)
    assert isinstance(reading, BoardReading) and not reading.stale and reading.events == []
    expected = {f"c1.f{j}.{d}" for j in range(3) for d in ("ir_f", "ir_s", "acc.x", "acc.y", "acc.z")}
    expected |= {f"c1.l{j}.als" for j in range(3)}
    assert set(reading.values) == expected
    assert all(isinstance(v, float) for v in reading.values.values())


def test_same_seed_same_trace_other_seed_other_trace():
    assert _trace_hash(11) == _trace_hash(11)
    assert _trace_hash(11) != _trace_hash(12)


def test_boards_are_independent_streams():
    # exchanging c2 in between must not change what c1 reads
    a, b = make_backend(seed=4, clusters=2), make_backend(seed=4, clusters=2)
    for k in range(1, 50):
        b.exchange("c2", {}, k * 0.1)
        assert a.exchange("c1", {}, k * 0.1).values == b.exchange("c1", {}, k * 0.1).values


def test_outputs_hold_until_changed_and_safe_state_turns_all_off(backend):
    _, on = run(backend, {"c1.l0.led": 1.0}, until=1.0)
    _, held = run(backend, {}, until=2.0, start=1.0)
    assert held["c1.l0.als"].mean() == pytest.approx(on["c1.l0.als"].mean(), rel=0.05)
    backend.safe_state()
    _, off = run(backend, {}, until=3.0, start=2.0)
    assert off["c1.l0.als"].mean() < 400


def test_levels_outside_0_1_are_clamped_and_reported(backend):
    reading = backend.exchange("c1", {"c1.l0.led": 1.7, "c1.l1.led": float("nan")}, 0.1)
    assert [(e.kind, e.source) for e in reading.events] == [("fault", "c1.l0.led"), ("fault", "c1.l1.led")]
    after = backend.exchange("c1", {}, 0.2).values
    assert 3000 < after["c1.l0.als"] < 4000 and after["c1.l1.als"] < 1500


def test_outputs_take_effect_after_the_reading_of_their_exchange(backend):
    # a reading never depends on outputs sent with or after it (the board samples, then applies)
    first = backend.exchange("c1", {"c1.l0.led": 1.0}, 0.05).values["c1.l0.als"]
    second = backend.exchange("c1", {"c1.l0.led": 0.0}, 0.10).values["c1.l0.als"]
    third = backend.exchange("c1", {}, 0.15).values["c1.l0.als"]
    assert first < 500 < 3000 < second and third < 500


def test_boards_exchanged_at_one_instant_read_that_instant():
    a, b = make_backend(seed=9, clusters=2), make_backend(seed=9, clusters=2)
    a.exchange("c1", {}, 0.5)
    b.exchange("c1", {}, 0.5)
    # c2 read after c1 at the same time in one backend, alone in the other: same values
    assert a.exchange("c2", {}, 0.5).values == b.exchange("c2", {"c2.l0.led": 1.0}, 0.5).values


def test_bad_calls_name_the_problem(backend):
    with pytest.raises(ValueError, match="no board 'c9'; boards: c1"):
        backend.exchange("c9", {}, 0.1)
    with pytest.raises(ValueError, match="no output channel 'c1.f0.ir_f'"):
        backend.exchange("c1", {"c1.f0.ir_f": 1.0}, 0.1)
    backend.exchange("c1", {}, 1.0)
    with pytest.raises(ValueError, match="is at t=1.0 s; it cannot go back to t=0.5 s"):
        backend.exchange("c1", {}, 0.5)


def test_a_batched_exchange_reads_and_writes_exactly_what_one_exchange_per_board_does():
    each, batched = make_backend(SCENARIO, seed=3, clusters=2), make_backend(SCENARIO, seed=3, clusters=2)
    assert isinstance(batched, BatchBackend)
    boards = ("c1", "c2")
    outputs = [f"{b}.{c}" for b in boards for c in ("f0.sma_l", "l0.led", "f1.motor")]
    inputs = [n for b in boards for n in each.sculpture.boards[b].names][::-1]  # any order
    exchange = batched.batch_exchange(outputs, inputs)
    limited = 0
    for k in range(1, 301):
        level = (k % 17) / 16
        levels = np.array([level, 1 - level, level] * 2)
        values, events = {}, []
        for i, b in enumerate(boards):
            reading = each.exchange(b, dict(zip(outputs[3 * i:3 * i + 3], levels[3 * i:3 * i + 3])), k * 0.1)
            values.update(reading.values)
            events += reading.events
        reading = exchange(levels, k * 0.1)
        assert isinstance(reading, BatchReading) and not reading.stale and reading.events == events
        assert reading.values.tolist() == [values[n] for n in inputs]
        limited += len(events)
    assert limited  # the boards' SMA limits cut the wires the same way in both


def test_a_batched_exchange_clamps_reports_and_names_unknown_channels(backend):
    exchange = backend.batch_exchange(["c1.l0.led", "c1.l1.led"], ["c1.l0.als", "c1.l1.als"])
    reading = exchange(np.array([1.7, float("nan")]), 0.1)
    assert [(e.kind, e.source) for e in reading.events] == [("fault", "c1.l0.led"), ("fault", "c1.l1.led")]
    after = exchange(np.array([1.0, 0.0]), 0.2).values
    assert 3000 < after[0] < 4000 and after[1] < 1500
    with pytest.raises(ValueError, match="no channel 'c1.l9.led'"):
        backend.batch_exchange(["c1.l9.led"], [])
    with pytest.raises(ValueError, match="call start first"):
        SimBackend().batch_exchange([], [])


def test_a_lone_light_unit_without_a_dot_in_its_name():
    sculpture = SimSculpture((
        SimDevice("led", "high_power_led", "b", "lamp", (0.0, 0.0, 2.0), ("led",)),
        SimDevice("als", "ambient_light", "b", "lamp", (0.0, 0.0, 2.0), ("als",)),
    ))
    backend = SimBackend()
    backend.start_sculpture(sculpture, 0)
    dark = backend.exchange("b", {"led": 1.0}, 0.1).values["als"]
    lit = backend.exchange("b", {}, 0.2).values["als"]
    assert lit > dark + 2500


def test_a_board_without_devices_exchanges_nothing():
    sculpture = SimSculpture((SimDevice("als", "ambient_light", "b", "", (0.0, 0.0, 2.0), ("als",)),), ("empty", "b"))
    backend = SimBackend()
    backend.start_sculpture(sculpture, 0)
    assert backend.exchange("empty", {}, 0.1).values == {}
    assert set(backend.exchange("b", {}, 0.1).values) == {"als"}
