"""Scenario files: the format, every kind of mistake reported with a place and a fix."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from sculptor.backends.sim import ScenarioError, load_scenario, parse_scenario
from sculptor.backends.sim.scenario import AmbientChange, EngineSwitch, Waypoint

FULL = '''
[scenario]
name = "demo"
description = "everything at once"
duration = "15min"

[ambient]
lux = 60
[[ambient.change]]
at = "300s"
lux = 200
over = "10s"

[[visitor]]
name = "ann"
radius = 0.25
path = [
  { at = 0, x = 3.0, y = -3.0 },
  { at = "6.5min", near = "c3.f2.ir_s", distance = 0.3 },
]

[[object]]
in_front_of = "c3.f2.ir_s"
from = "450s"
until = "480s"

[[touch]]
fin = "c1.f0"
from = 10
until = "12000ms"
strength = 0.8

[[switch]]
at = "450s"
target = "c2"
engine = "prescribed"
'''


def _problems(text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, "s.toml")
    return str(info.value)


def test_full_scenario_becomes_plain_data():
    s = parse_scenario(FULL, "demo.toml")
    assert (s.name, s.duration, s.steps) == ("demo", 900.0, None)
    assert s.ambient.lux == 60 and s.ambient.changes == (AmbientChange(300.0, 200.0, 10.0),)
    assert s.visitors[0].radius == 0.25
    assert s.visitors[0].path == (Waypoint(0.0, 3.0, -3.0), Waypoint(390.0, None, None, "c3.f2.ir_s", 0.3))
    assert (s.objects[0].sensor, s.objects[0].start, s.objects[0].end, s.objects[0].distance) == ("c3.f2.ir_s", 450.0, 480.0, 0.1)
    assert (s.touches[0].start, s.touches[0].end, s.touches[0].strength) == (10.0, 12.0, 0.8)
    assert s.switches == (EngineSwitch(450.0, "c2", "prescribed"),)


def test_an_empty_file_is_an_empty_room():
    s = parse_scenario("", "quiet.toml")
    assert s.name == "quiet" and s.visitors == () and s.duration is None


def test_toml_syntax_error_gives_the_line():
    text = '[scenario]\nduration = "900s"\nname = "unclosed\n'
    assert _problems(text).startswith("s.toml:3: column")
    assert "not valid TOML" in _problems(text)


def test_unknown_key_has_line_key_path_and_suggestion():
    text = '[scenario]\nname = "x"\n\n[[object]]\nin_front_of = "c1.f0.ir_s"\nfrom = 1\nuntill = 3\n'
    message = _problems(text)
    assert "s.toml:7: object[1].untill: unknown key 'untill'. did you mean 'until'?" in message
    assert "s.toml:4: object[1]: 'until' is required" in message


def test_bad_times_and_windows():
    message = _problems('[[touch]]\nfin = "c1.f0"\nfrom = "soon"\nuntil = -2\n')
    assert "touch[1].from: 'soon' is not a time" in message and '"450s"' in message
    assert "touch[1].until: a time cannot be negative" in message
    assert "ends (1 s) before it starts (5 s)" in _problems('[[touch]]\nfin = "f"\nfrom = 5\nuntil = 1\n')


def test_every_problem_is_reported_at_once():
    text = (
        '[scenario]\nduration = 10\nsteps = 5\n'
        '[[visitor]]\npath = [{at = 5, x = 0, y = 0}, {at = 1, x = 1, y = 1}]\n'
        '[[visitor]]\npath = [{at = 2}]\n'
        '[[switch]]\nat = 3\nengine = "cbl"\n'
        '[ambient]\nlux = "bright"\n'
    )
    lines = _problems(text).splitlines()
    assert len(lines) == 5, lines
    assert any("give either 'duration' or 'steps'" in l for l in lines)
    assert any("visitor[1].path: path points are not in time order" in l for l in lines)
    assert any("visitor[2].path[1]: a path point needs x and y, or near" in l for l in lines)
    assert any("switch[1].engine: 'cbl' is not one of cbla, prescribed, hybrid. did you mean 'cbla'?" in l for l in lines)
    assert any("ambient.lux: expected a number, got a string" in l for l in lines)


def test_wrong_shapes_never_raise_anything_but_scenario_error():
    for text in ('visitor = 3\n', '[[visitor]]\npath = "here"\n', 'scenario = [1]\n', '[[object]]\nin_front_of = 4\nfrom=1\nuntil=2\n',
                 '[scenario]\nsteps = 0\n', '[[ambient.change]]\nat = 5\nlux = -1\n', '[[switch]]\nat = true\nengine = "cbla"\n'):
        with pytest.raises(ScenarioError):
            parse_scenario(text, "s.toml")


def test_missing_and_unreadable_files(tmp_path: Path):
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "nope.toml")
    binary = tmp_path / "b.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ScenarioError, match="UTF-8"):
        load_scenario(binary)


def test_a_file_saved_with_a_byte_order_mark_and_crlf_reads_as_the_plain_one(tmp_path: Path):
    plain, windows = tmp_path / "plain.toml", tmp_path / "windows.toml"
    plain.write_text(FULL, encoding="utf-8")
    windows.write_bytes(b"\xef\xbb\xbf" + FULL.replace("\n", "\r\n").encode())
    assert replace(load_scenario(windows), source=None) == replace(load_scenario(plain), source=None)


def test_overlapping_ambient_changes():
    text = '[[ambient.change]]\nat = 10\nlux = 100\nover = 20\n[[ambient.change]]\nat = 15\nlux = 5\n'
    assert "starts before the one at 10 s has finished" in _problems(text)
