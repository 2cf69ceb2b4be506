"""The prescribed engine against the test bed's rules: response time, hysteresis, pulse, hold, bend direction."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sculptor.graph import Action, Compare, Prescribed, RandomActivation, Rule, Trigger
from sculptor.prescribed import PrescribedEngine
from tests.prescribed import testbed

IR_F, IR_S = "c1.f0.ir_f", "c1.f0.ir_s"


def run(engine: PrescribedEngine, period: float, readings, channel: str) -> list[float]:
    """Tick at `period` through `readings` (one raw value per tick) of one channel."""
    return [engine.tick(i * period, {channel: r}) for i, r in enumerate(readings)]


@pytest.mark.parametrize(
    ("spec", "channel", "period"),
    [(testbed.light(probability=0.0), IR_F, 1.0), (testbed.reflex(), IR_S, 0.5)],
)
def test_a_trigger_produces_a_response_within_one_node_period(spec, channel, period):
    engine = PrescribedEngine(spec, seed=1)
    levels = run(engine, period, [0] * 10 + [2000] * 3, channel)
    assert levels[:10] == [0.0] * 10
    assert levels[10] == 1.0  # the first tick that sees the object responds


def test_hysteresis_no_chatter_between_800_and_1000():
    engine = PrescribedEngine(testbed.light(probability=0.0), seed=1)
    rng = np.random.default_rng(5)
    noise = list(rng.uniform(801, 999, 200))
    # From off, readings between the thresholds never switch it on.
    assert set(run(engine, 1.0, noise, IR_F)) == {0.0}
    # Once on, the same band keeps it on long after the 3 s hold: no chatter.
    t0 = 200.0
    assert engine.tick(t0, {IR_F: 1200}) == 1.0
    on = [engine.tick(t0 + 1 + i, {IR_F: r}) for i, r in enumerate(noise)]
    assert set(on) == {1.0}
    assert engine.tick(t0 + 1 + len(noise), {IR_F: 799}) == 0.0


def test_pulse_is_one_second_on_one_second_off():
    engine = PrescribedEngine(testbed.reflex(), seed=1)
    t, levels = 0.0, []
    for _ in range(100):  # 0.1 s ticks built by addition, as a clock would
        levels.append(engine.tick(t, {IR_S: 1500}))
        t += 0.1
    assert levels == ([1.0] * 10 + [0.0] * 10) * 5
    assert engine.tick(t, {IR_S: 700}) == 0.0  # below 800: off, whatever the phase


def test_pulse_at_the_reflex_period():
    engine = PrescribedEngine(testbed.reflex(), seed=1)
    assert run(engine, 0.5, [1500] * 8, IR_S) == [1.0, 1.0, 0.0, 0.0] * 2


def test_hold_keeps_the_light_on_for_three_seconds():
    engine = PrescribedEngine(testbed.light(probability=0.0), seed=1)
    levels = run(engine, 0.5, [1500] + [0] * 9, IR_F)  # one reading above, then gone
    assert levels == [1.0] * 6 + [0.0] * 4  # on at 0.0 .. 2.5 s, off from 3.0 s


def test_hold_does_not_cut_a_longer_trigger_short():
    engine = PrescribedEngine(testbed.light(probability=0.0), seed=1)
    assert run(engine, 1.0, [1500] * 6 + [900] * 2 + [500], IR_F) == [1.0] * 8 + [0.0]


SCOUT_L, SCOUT_R = "c1.f1.ir_s", "c1.f2.ir_s"


@pytest.mark.parametrize(
    ("left_scout", "right_scout", "left_wire", "right_wire"),
    [
        (0, 0, 1.0, 1.0),  # neither scout: straight down (both wires)
        (1500, 1500, 1.0, 1.0),  # both: straight down
        (1500, 0, 1.0, 0.0),  # left scout active: bends toward the left
        (0, 1500, 0.0, 1.0),  # right scout active: bends toward the right
    ],
)
def test_half_fin_bends_toward_the_active_neighbouring_scout(left_scout, right_scout, left_wire, right_wire):
    left = PrescribedEngine(testbed.half_fin(IR_F, own_scout=SCOUT_L, other_scout=SCOUT_R), seed=1)
    right = PrescribedEngine(testbed.half_fin(IR_F, own_scout=SCOUT_R, other_scout=SCOUT_L), seed=1)
    rest = {IR_F: 0, SCOUT_L: left_scout, SCOUT_R: right_scout}
    assert (left.tick(0.0, rest), right.tick(0.0, rest)) == (0.0, 0.0)  # no object at the Fin: at rest
    seen = {**rest, IR_F: 1500}
    assert (left.tick(5.0, seen), right.tick(5.0, seen)) == (left_wire, right_wire)
    gone = {**rest, IR_F: 500}
    assert (left.tick(10.0, gone), right.tick(10.0, gone)) == (0.0, 0.0)  # released when the Fin IR drops


def test_ramp_moves_at_its_rate_and_otherwise_hold_keeps_the_level():
    rule = Rule(Trigger((Compare(IR_F, ">", 1000),), ()), Action("ramp", 1.0, rate=0.5), ())
    spec = Prescribed((rule,), Action("hold", 0.0), None)
    engine = PrescribedEngine(spec, seed=1)
    assert run(engine, 0.5, [1500] * 6 + [0] * 3, IR_F) == [0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 1.0, 1.0, 1.0]


def test_first_rule_in_force_wins():
    first = Rule(Trigger((Compare("a", ">", 1),), ()), Action("set", 0.3), ())
    second = Rule(Trigger((Compare("b", ">", 1),), ()), Action("set", 0.9), ())
    engine = PrescribedEngine(Prescribed((first, second), testbed.OFF, None), seed=1)
    assert engine.tick(0, {"a": 2, "b": 2}) == 0.3
    assert engine.tick(1, {"a": 0, "b": 2}) == 0.9
    assert engine.tick(2, {"a": 0, "b": 0}) == 0.0


def test_state_round_trip_through_json_continues_bit_for_bit():
    spec = testbed.light(probability=0.3)
    a = PrescribedEngine(spec, seed=11)
    rng = np.random.default_rng(2)
    readings = rng.choice([0, 900, 1500], size=400)
    for i, r in enumerate(readings[:200]):
        a.tick(float(i), {IR_F: r})
    b = PrescribedEngine(spec, seed=999)
    b.set_state(json.loads(json.dumps(a.get_state())))
    for i, r in enumerate(readings[200:], start=200):
        assert a.tick(float(i), {IR_F: r}) == b.tick(float(i), {IR_F: r})


def test_inputs_lists_what_a_tick_reads():
    spec = testbed.light(neighbours=("c1.f0.reflex_l",))
    engine = PrescribedEngine(spec, seed=1, activity="c1.activity")
    assert engine.inputs == (IR_F, "node:c1.f0.reflex_l", "node:c1.activity")


def test_missing_input_names_the_channel():
    engine = PrescribedEngine(testbed.reflex(), seed=1)
    with pytest.raises(ValueError, match="'c1.f0.ir_s'"):
        engine.tick(0.0, {"c1.f0.ir_f": 0})


def test_time_going_backwards_is_refused():
    engine = PrescribedEngine(testbed.reflex(), seed=1)
    engine.tick(1.0, {IR_S: 0})
    with pytest.raises(ValueError, match="before the previous tick"):
        engine.tick(0.5, {IR_S: 0})


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (Action("ramp", 1.0), "needs a positive 'rate'"),
        (Action("pulse", 1.0, on_time=1.0), "needs a positive 'on_time'"),
        (Action("blink", 1.0), "not one of"),
        (Action("set", 1.5), r"must lie in \[0, 1\]"),
    ],
)
def test_bad_actions_are_refused_with_the_place_named(action, message):
    rule = Rule(Trigger((Compare(IR_F, ">", 1000),), ()), action, ())
    with pytest.raises(ValueError, match=f"c1.l0, rule 1: .*{message}"):
        PrescribedEngine(Prescribed((rule,), testbed.OFF, None), seed=1, name="c1.l0")


def test_cluster_probability_without_an_activity_node_is_refused():
    with pytest.raises(ValueError, match="cluster activity node"):
        PrescribedEngine(testbed.light(probability=None), seed=1)


def test_bad_operator_is_refused():
    rule = Rule(Trigger((Compare(IR_F, "=>", 1000),), ()), Action("set", 1.0), ())
    with pytest.raises(ValueError, match="operator '=>'"):
        PrescribedEngine(Prescribed((rule,), testbed.OFF, RandomActivation(1.0, 0.1, testbed.OFF, (), 0.0)), seed=1)


def test_resume_after_a_pause_neither_catches_up_nor_jumps():
    rule = Rule(Trigger((Compare(IR_F, ">", 1000),), ()), Action("ramp", 1.0, rate=0.1), ())
    spec = Prescribed((rule,), Action("hold", 0.0), RandomActivation(1.0, 0.5, Action("set", 1.0), (), 0.0))
    engine = PrescribedEngine(spec, seed=3)
    engine.tick(0.0, {IR_F: 0})
    engine.resume(level=0.4)  # the CBLA engine ran for 100 s and left the output at 0.4
    assert engine.tick(100.0, {IR_F: 1500}) == 0.4  # no 100 s ramp step
    assert engine.tick(101.0, {IR_F: 1500}) == pytest.approx(0.5)
    paused = PrescribedEngine(testbed.light(probability=0.5), seed=3)
    quiet = {IR_F: 0}
    paused.tick(0.0, quiet)
    paused.resume(level=0.0)
    assert paused.tick(1000.0, quiet) == 0.0  # 1000 missed checks are not drawn at once


@settings(max_examples=60, deadline=None)
@given(
    readings=st.lists(st.sampled_from([0.0, 799.0, 800.0, 900.0, 1000.0, 1001.0, 4095.0]), min_size=2, max_size=120),
    cut=st.integers(1, 119),
    seed=st.integers(0, 2**32 - 1),
)
def test_levels_stay_in_range_and_a_restored_engine_continues_identically(readings, cut, seed):
    spec = testbed.light(probability=0.3)
    a = PrescribedEngine(spec, seed=seed)
    levels = [a.tick(0.5 * i, {IR_F: r}) for i, r in enumerate(readings[:cut])]
    b = PrescribedEngine(spec, seed=0)
    b.set_state(json.loads(json.dumps(a.get_state())))
    for i, r in enumerate(readings[cut:], start=cut):
        level = a.tick(0.5 * i, {IR_F: r})
        assert level == b.tick(0.5 * i, {IR_F: r})
        levels.append(level)
    assert all(0.0 <= x <= 1.0 for x in levels)
