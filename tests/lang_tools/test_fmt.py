"""`sculptor fmt`: canonical, idempotent, comments kept, and the same graph."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from sculptor.cli import main
from sculptor.lang import ParseError, compile_source
from sculptor.lang.fmt import format_source

ROOT = Path(__file__).parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.sculpt"))
#: every .sculpt file shipped or used by the tests (the broken corpus too, where it parses)
FIXTURES = EXAMPLES + sorted((ROOT / "tests").rglob("*.sculpt"))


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
        "  prescribed { when l>(1+2)*3 until l< -(4-1) { set 50%,hold 2 s }\n otherwise{off} }\n"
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
        "        when l > (1 + 2) * 3 until l < -(4 - 1) { set 50 %, hold 2 s }\n"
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


# ------------------------------------------------ the shipped files are canonical
# (issue 18, defect 6: `sculptor fmt --check examples/*.sculpt` failed on all four)


def test_the_readme_command_fmt_check_passes_on_the_examples():
    exe = Path(sys.executable).with_name("sculptor")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "sculptor.cli"]
    proc = subprocess.run(cmd + ["fmt", "--check", *map(str, EXAMPLES)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert len(EXAMPLES) == 4


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: str(p.relative_to(ROOT)))
def test_format_is_idempotent_and_keeps_what_the_file_compiles_to(path: Path):
    text = path.read_text()
    try:
        once = format_source(text, str(path))
    except ParseError:  # fmt refuses exactly the files the compiler cannot parse
        assert any(d.code.startswith(("E0", "E1")) for d in compile_source(text, str(path)).diagnostics)
        return
    assert format_source(once, str(path)) == once
    before, after = compile_source(text, str(path)), compile_source(once, str(path))
    assert [d.code for d in after.diagnostics] == [d.code for d in before.diagnostics]
    if before.graph is not None:
        assert _graph(once, str(path)) == _graph(text, str(path))


def test_one_line_blocks_stay_on_one_line_and_long_ones_split():
    text = ('board b { serial = "1" }\n'
            'sma_wire w { pin = "pwm1"  max_on_time = 2 s  cooldown = 10 s  position = (0.6 * 2 + 0.1, 0, 2.2) }\n'
            "led l {\n    pin = 3\n}\n"
            f"led m {{ position = ({', '.join(['1.5'] * 60)}) }}\n")
    assert format_source(text).splitlines()[:5] == text.splitlines()[:5]
    assert format_source(text).splitlines()[5:] == ["led m {", f"    position = ({', '.join(['1.5'] * 60)})", "}"]


def test_blank_lines_are_kept_after_comments_and_between_statements():
    text = "# A sculpture.\n# Two lines.\n\nsculpture \"s\"\n\n\n\nboard b { }\n# about l\n\nled l { }\n"
    assert format_source(text) == "# A sculpture.\n# Two lines.\n\nsculpture \"s\"\n\nboard b { }\n# about l\n\nled l { }\n"


def test_a_percentage_keeps_its_space():
    assert format_source("x = 100 %\ny = 5%\nz = 5s\n") == "x = 100 %\ny = 5 %\nz = 5 s\n"
