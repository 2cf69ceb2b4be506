"""`sculptor fmt`: canonical, idempotent, comments kept, and the same graph."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from sculptor.cli import main
from sculptor.lang import compile_source
from sculptor.lang.fmt import format_source

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.sculpt"))


def _without_spans(value):
    if isinstance(value, dict):
        return {k: _without_spans(v) for k, v in value.items() if k != "span"}
    if isinstance(value, list):
        return [_without_spans(v) for v in value]
    return value


def _graph(text: str, path: str) -> dict:
    result = compile_source(text, path)
    assert result.graph is not None, [d.message for d in result.diagnostics]
    return _without_spans(json.loads(result.graph.to_json()))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_format_is_idempotent(path: Path):
    once = format_source(path.read_text(), str(path))
    assert format_source(once, str(path)) == once


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_formatted_file_compiles_to_the_same_graph(path: Path):
    text = path.read_text()
    assert _graph(format_source(text, str(path)), str(path)) == _graph(text, str(path))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_comment_survives(path: Path):
    text = path.read_text()
    comments = [line.split("#", 1)[1].strip() for line in text.splitlines() if line.lstrip().startswith("#")]
    formatted = format_source(text, str(path))
    for c in comments:
        assert c in formatted


def test_canonical_layout():
    messy = (
        'sculpture   "s"\n'
        "board b {serial=\"1\"   protocol=1}\n"
        "led   l { pin = 3 }   # the LED\n"
        "node n:generic{output=l\n"
        "  period = 1s inputs=[ ]\n"
        "  prescribed { when l>(1+2)*3 until l< -(4-1) { set 50%,hold 2 s } otherwise{off} }\n"
        "}\n"
    )
    assert format_source(messy) == (
        'sculpture "s"\n'
        'board b { serial = "1"  protocol = 1 }\n'
        "led l { pin = 3 }  # the LED\n"
        "node n : generic {\n"
        "    output = l\n"
        "    period = 1 s\n"
        "    inputs = []\n"
        "    prescribed {\n"
        "        when l > (1 + 2) * 3 until l < -(4 - 1) { set 50%, hold 2 s }\n"
        "        otherwise { off }\n"
        "    }\n"
        "}\n"
    )


def test_parentheses_only_where_needed():
    text = "x = 1 - (2 - 3)\ny = (1 - 2) - 3\nz = (4 * 5) + 6\nw = 2 * (3 + 4)\n"
    assert format_source(text) == "x = 1 - (2 - 3)\ny = 1 - 2 - 3\nz = 4 * 5 + 6\nw = 2 * (3 + 4)\n"


def test_comments_inside_one_line_statements_move_before_it():
    text = "x = [1,  # one\n  2]\n"
    assert format_source(text) == "# one\nx = [1, 2]\n"


def test_fmt_check_and_rewrite(tmp_path):
    f = tmp_path / "a.sculpt"
    f.write_text('sculpture "a"\nled   l{pin=1}\n')
    runner = CliRunner()
    checked = runner.invoke(main, ["fmt", "--check", str(f)])
    assert checked.exit_code == 1 and "would reformat" in checked.output
    assert f.read_text() == 'sculpture "a"\nled   l{pin=1}\n'
    assert runner.invoke(main, ["fmt", str(f)]).exit_code == 0
    assert f.read_text() == 'sculpture "a"\nled l { pin = 1 }\n'
    assert runner.invoke(main, ["fmt", "--check", str(f)]).exit_code == 0


def test_fmt_of_broken_file_reports_and_keeps_it(tmp_path):
    f = tmp_path / "b.sculpt"
    f.write_text("node a {\n")
    result = CliRunner().invoke(main, ["fmt", str(f)])
    assert result.exit_code == 1
    assert "b.sculpt:1:8" in result.output and "E103" in result.output
    assert f.read_text() == "node a {\n"
