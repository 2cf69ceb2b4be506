"""Units against what each option expects: times (ms, s, min; Hz for a
period), levels (0..1 or %), plain numbers and counts (no unit)."""

import pytest

from sculptor.lang import compile_source

BASE = """board b { }
ir_proximity ir { }
sma_wire w { %(wire)s }
sma_controller c { drives = w  %(ctl)s }
node n : half_fin { output = c  inputs = [ir]  %(node)s  cbla { %(cbla)s } }
"""


def compile_with(wire="", ctl="", node="", cbla=""):
    return compile_source(BASE % dict(wire=wire, ctl=ctl, node=node, cbla=cbla), "u.sculpt")


@pytest.mark.parametrize("text,seconds", [("3 s", 3.0), ("3000 ms", 3.0), ("0.05 min", 3.0), ("3", 3.0), ("0.25 Hz", 4.0)])
def test_period_accepts_times_and_frequencies(text, seconds):
    r = compile_with(node=f"period = {text}")
    assert r.ok and r.graph.node("n").period == pytest.approx(seconds)


@pytest.mark.parametrize("option", ["max_on_time", "cooldown", "min_period"])
def test_sma_times_refuse_hz_and_percent(option):
    for unit in ("Hz", "%"):
        r = compile_with(wire=f"{option} = 2 {unit}")
        assert [d.code for d in r.diagnostics if d.is_error] == ["E308"], unit
        assert option in r.diagnostics[0].message


@pytest.mark.parametrize("text,level", [("60 %", 0.6), ("0.6", 0.6)])
def test_levels_accept_fractions_and_percent(text, level):
    r = compile_with(wire=f"max_level = {text}")
    assert r.ok and r.graph.device("w").sma.max_level == pytest.approx(level)


@pytest.mark.parametrize("clause", ["kp = 12 s", "k_cool = 5 %", "k_heat = 1 Hz"])
def test_plain_numbers_refuse_units(clause):
    r = compile_with(ctl=clause)
    (d,) = [d for d in r.diagnostics if d.is_error]
    assert d.code == "E308" and "plain number" in d.message


@pytest.mark.parametrize("clause", ["rel_window = 10 s", "zoom_candidates = 5 %", "n_candidates = 3 ms"])
def test_counts_refuse_units(clause):
    r = compile_with(cbla=clause)
    (d,) = [d for d in r.diagnostics if d.is_error]
    assert d.code == "E308"


def test_counts_must_be_whole():
    r = compile_with(cbla="rel_window = 10.5")
    (d,) = [d for d in r.diagnostics if d.is_error]
    assert d.code == "E311" and "whole number" in d.message


def test_level_above_one_is_out_of_range():
    r = compile_with(wire="max_level = 120 %")
    (d,) = [d for d in r.diagnostics if d.is_error]
    assert d.code == "E307" and "between 0 and 1" not in d.message and "(it is 1.2)" in d.message
