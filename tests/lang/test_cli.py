"""`sculptor validate` and `sculptor compile` through click's CliRunner."""

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from sculptor.cli import main
from sculptor.graph import Graph

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def run(monkeypatch):
    monkeypatch.chdir(ROOT)
    runner = CliRunner(mix_stderr=False) if "mix_stderr" in CliRunner.__init__.__code__.co_varnames else CliRunner()
    return lambda *args: runner.invoke(main, list(args))


def test_validate_clean_examples_exit_0(run):
    r = run("validate", "examples/testbed.sculpt", "examples/single_light.sculpt")
    assert r.exit_code == 0, r.output
    assert "examples/testbed.sculpt: ok (60 nodes, 111 links)" in r.stdout


def test_validate_errors_exit_1_with_rendered_diagnostics_on_stderr(run):
    r = run("validate", "tests/broken/undefined_name.sculpt")
    assert r.exit_code == 1
    assert "tests/broken/undefined_name.sculpt:7:15: error[E207]: 'alss' is not declared." in r.stderr
    assert "Did you mean 'als'?" in r.stderr
    assert r.stdout == ""


def test_validate_usage_errors_exit_2(run):
    assert run("validate").exit_code == 2
    assert run("validate", "no/such/file.sculpt").exit_code == 2
    assert run("validate", "--format", "xml", "examples/testbed.sculpt").exit_code == 2


def test_validate_json_lists_every_diagnostic(run):
    r = run("validate", "--format", "json", "tests/broken/parameter_ranges.sculpt", "examples/single_light.sculpt")
    assert r.exit_code == 1
    data = json.loads(r.stdout)
    assert [(d["line"], d["col"], d["code"]) for d in data] == [(9, 34, "E307"), (10, 27, "E307"), (11, 22, "E307"), (12, 22, "E307")]
    assert set(data[0]) == {"code", "severity", "message", "hint", "file", "line", "col", "end_line", "end_col", "option"}


def test_validate_warnings_keep_exit_0(run):
    r = run("validate", "tests/broken/unused_device.sculpt")
    assert r.exit_code == 0 and "W301" in r.stderr and "1 warning" in r.stdout


def test_compile_to_file_and_stdout(run, tmp_path):
    out = tmp_path / "g.json"
    r = run("compile", "examples/testbed.sculpt", "--links", "random_mode", "--profile", "low_sensitivity", "-o", str(out))
    assert r.exit_code == 0, r.stderr
    g = Graph.from_json(out.read_text())
    assert (len(g.nodes), len(g.links), g.link_set, g.profile) == (60, 111, "random_mode", "low_sensitivity")
    r = run("compile", "examples/single_light.sculpt")
    assert r.exit_code == 0 and Graph.from_json(r.stdout).nodes[0].name == "light"


def test_compile_unknown_profile_is_a_command_line_error(run):
    r = run("compile", "examples/testbed.sculpt", "--profile", "low")
    assert r.exit_code == 2
    assert "--profile: error[E213]: There is no profile called 'low'." in r.stderr and r.stdout == ""


def test_graph_refuses_an_output_it_cannot_draw(run, tmp_path):
    target = tmp_path / "g.jpg"
    r = run("graph", "examples/single_light.sculpt", "-o", str(target))
    assert r.exit_code == 2 and "cannot draw a .jpg file" in r.stderr
    assert not target.exists()
    r = run("graph", "examples/single_light.sculpt", "--format", "dot", "-o", str(target))
    assert r.exit_code == 0 and target.read_text().startswith("digraph")


def test_the_top_level_help_keeps_each_first_sentence_whole(run):
    text = run("--help").stdout
    assert "analyze   Activation, latency and variety of a logged run." in text


@pytest.mark.parametrize("command", [["validate"], ["compile", "-o", "{tmp}/g.json"], ["fmt", "--check"]])
def test_the_language_commands_load_no_plotting_learning_or_serial_library(command, tmp_path):
    """A whole `sculptor validate` process pays for none of matplotlib, scikit-learn, scipy, pyserial or numpy."""
    import subprocess
    import sys

    args = [a.replace("{tmp}", str(tmp_path)) for a in command] + [str(ROOT / "examples" / "testbed.sculpt")]
    probe = ("import sys\nfrom sculptor.cli import main\ntry:\n    main(%r)\nexcept SystemExit as exc:\n    code = exc.code\n"
             "print(sorted(m for m in ('matplotlib', 'sklearn', 'scipy', 'serial', 'numpy') if m in sys.modules))\n"
             "sys.exit(code)\n") % (args,)
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "[]"
