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


# ----------------------------------------------------------- one unit table
# The language, the command line and scenario files read sculptor.units; a
# quantity means the same in all three (issue 18, defect 2).

import click  # noqa: E402

from sculptor import units  # noqa: E402
from sculptor.backends.sim import parse_scenario  # noqa: E402
from sculptor.cli.options import DURATION  # noqa: E402

TIME_SPELLINGS = [(s, u.factor) for u in units.of("time") for s in u.spellings]


def _cli_seconds(text: str) -> float:
    return DURATION.convert(text, None, None)


def _scenario_seconds(text: str) -> float:
    return parse_scenario(f'[scenario]\nduration = "{text}"\n').duration


@pytest.mark.parametrize("spelling,factor", TIME_SPELLINGS)
def test_a_time_unit_means_the_same_in_the_language_the_cli_and_scenario_files(spelling, factor):
    # (a 1 ms on-time, so that even a short cool-down is within the board's ceiling of 4 x the on-time;
    # a period long enough for the node's 20 samples, a cool-down of at most an hour)
    amount = 250 if factor < 0.1 else 0.5 if factor >= 3600 else 5
    r = compile_with(wire=f"max_on_time = 1 ms  cooldown = {amount} {spelling}  min_period = {amount} {spelling}",
                     node=f"period = {amount} {spelling}")
    assert r.ok, [d.message for d in r.diagnostics]
    assert r.graph.device("w").sma.cooldown == r.graph.node("n").period == pytest.approx(amount * factor)
    assert _cli_seconds(f"3{spelling}") == pytest.approx(3 * factor)
    assert _scenario_seconds(f"3{spelling}") == pytest.approx(3 * factor)


@pytest.mark.parametrize("text,seconds", [("1 m", 60.0), ("1 h", 3600.0), ("1 min", 60.0), ("1.5 min", 90.0)])
def test_minutes_and_hours_in_a_sculpture(text, seconds):
    r = compile_with(node=f"period = {text}")
    assert r.ok, [(d.code, d.message, d.hint) for d in r.diagnostics]
    assert r.graph.node("n").period == pytest.approx(seconds)


def test_the_cli_and_scenario_files_refuse_the_same_non_durations():
    for text in ("5sec", "1Hz", "2 %", "ten"):
        with pytest.raises(click.BadParameter):
            _cli_seconds(text)
        with pytest.raises(Exception, match="is not a time"):
            _scenario_seconds(text)


@pytest.mark.parametrize("unit", units.UNITS, ids=lambda u: u.symbol)
def test_a_hint_never_offers_a_unit_of_another_dimension(unit):
    for word in unit.words + tuple(s.upper() for s in unit.spellings):
        assert units.closest(word, (unit.dimension,)) in units.of(unit.dimension)
    for other in {u.dimension for u in units.UNITS} - {unit.dimension}:
        for word in unit.words:
            guess = units.closest(word, (other,))
            assert guess is None or guess.dimension == other


@pytest.mark.parametrize("word,meant", [("sec", "s"), ("seconds", "s"), ("msec", "ms"), ("mss", "ms"),
                                        ("minutes", "min"), ("hr", "h"), ("hours", "h"), ("hz", "Hz"), ("pct", "%")])
def test_a_misspelt_time_is_offered_a_time_and_a_frequency_a_frequency(word, meant):
    (d,) = compile_with(node=f"period = 5 {word}").diagnostics
    assert d.code == "E107" and d.hint.endswith(f"did you mean 5 {meant}?")


def test_a_duration_shows_its_unit_in_the_help_defaults():
    from click.testing import CliRunner

    from sculptor.cli import main

    text = CliRunner().invoke(main, ["poke", "--help"]).output
    assert "[default: 1 s]" in text and "1.0" not in text
    assert "[default: 30 s]" in CliRunner().invoke(main, ["analyze", "--help"]).output


# ------------------------------------------------ a misspelt unit is E107
# whatever follows it (issue 18, defect 3): the parser used to read
# `period = 5 seconds` + `cbla { }` as a declaration of kind 'seconds'.

UNIT_HEAD = "board b { }\nambient_light als { }\nhigh_power_led led { }\nled_driver drv { drives = led }\n"
FOLLOWERS = ["cbla { }", "samples = 1", "prescribed { otherwise { off } }", "}", ""]


@pytest.mark.parametrize("follow", FOLLOWERS)
@pytest.mark.parametrize("value,word,col", [("5sec", "sec", 13), ("50 mss", "mss", 15), ("5 seconds", "seconds", 14),
                                            ("5000 msec", "msec", 17), ("2 hz", "hz", 14)])
def test_every_misspelt_unit_is_e107_at_the_unit(value, word, col, follow):
    closing = "" if follow == "}" else "\n}"
    src = UNIT_HEAD + f"node n : light {{\n  output = drv\n  inputs = [als]\n  period = {value}\n  {follow}{closing}\n"
    diags = compile_source(src, "t.sculpt").diagnostics
    assert [(d.code, d.span.line, d.span.col, d.span.end_col, d.message) for d in diags] == [
        ("E107", 8, col, col + len(word), f"'{word}' is not a unit.")]


def test_a_misspelt_unit_at_the_end_of_the_file_is_e107():
    (d,) = compile_source("x = 5 seconds", "e.sculpt").diagnostics
    assert (d.code, d.span.line, d.span.col) == ("E107", 1, 7)


def test_a_unit_word_after_a_number_is_still_a_name_when_it_is_no_unit():
    r = compile_source("board b { }\nled l { pin = 3  range = 0..1 }\nnode n { output = l  period = 2  cbla { } }\n", "n.sculpt")
    assert [d.code for d in r.diagnostics] == ["E310"]  # no inputs; but 'range' and 'cbla' were read as names


def test_a_keyword_after_a_number_is_not_taken_for_a_unit():
    src = UNIT_HEAD + "node n : light {\n  output = drv\n  prescribed { when als > 5 and als < { set 1 } }\n}\n"
    (d,) = compile_source(src, "k.sculpt").diagnostics
    assert (d.code, d.span.line, d.span.col, d.message) == ("E101", 7, 39, "Unexpected '{'.")


@pytest.mark.parametrize("clause,hint", [
    ("max_on_time = 2 %", "Write 'max_on_time' as a time (ms, s, min, h), e.g. max_on_time = 2 s."),
    ("max_level = 2 s", "Write 'max_level' as a level (0..1 or a percentage), e.g. max_level = 50 %."),
])
def test_a_unit_of_the_wrong_dimension_is_offered_one_of_the_right_dimension(clause, hint):
    (d,) = compile_with(wire=clause).diagnostics
    assert (d.code, d.hint) == ("E308", hint)
