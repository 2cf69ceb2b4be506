"""Every command's exit codes (README.md, docs/runtime.md): one case per code each command can give.

0 ok; 1 the user's input or environment is wrong (a file's contents, a
missing board, a log file that is not one, an output that cannot be
written); 2 the command line itself is wrong (click's usage errors, an
unknown option value such as ``--links nosuch``, contradicting options).
Each case runs the real command through click's CliRunner and checks the
code, a phrase of the message that names the problem, and that no
traceback reached the user.
"""

from __future__ import annotations

import shlex
import shutil
from dataclasses import dataclass
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from sculptor.cli import COMMANDS, main
from tests.teensy.hostfw import firmware_binary, start_board
from tests.teensy.test_cli import LEARNING_LIGHT, LIGHT

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@dataclass(frozen=True)
class Case:
    """``sculptor COMMAND ARGS`` exits with ``code`` and its output says ``says``; ``board``: on a host-built board."""

    command: str
    code: int
    args: str
    says: str
    board: bool = False

    def __str__(self) -> str:
        return f"{self.command} {self.code}: {self.args}"


CASES = [
    Case("validate", 0, "{testbed}", "ok (60 nodes"),
    Case("validate", 1, "{broken}", "error[E"),
    Case("validate", 2, "{testbed} --links nosuch", "--links: error[E213]: There is no link set called 'nosuch'."),
    Case("validate", 2, "{testbed} --format xml", "Invalid value for '--format'"),
    Case("compile", 0, "{light} -o {out}/g.json", "wrote"),
    Case("compile", 1, "{broken}", "error[E"),
    Case("compile", 1, "{light} -o {out}/no/such/folder/g.json", "cannot write"),
    Case("compile", 2, "{testbed} --profile nosuch", "--profile: error[E213]"),
    Case("graph", 0, "{light} -o {out}/g.dot", "drew"),
    Case("graph", 1, "{broken}", "error[E"),
    Case("graph", 2, "{light} -o {out}/g.jpg", "cannot draw a .jpg file"),
    Case("graph", 2, "{light} --format svg -o {out}/g.png", "names a .png file but --format is svg"),
    Case("fmt", 0, "--check {light}", ""),
    Case("fmt", 1, "--check {unformatted}", "would reformat"),
    Case("fmt", 2, "--check", "Missing argument 'FILES...'"),
    Case("simulate", 0, "{light} --steps 5 --no-log", "simulated time"),
    Case("simulate", 0, "{copied} --scenario single_trigger --steps 5 --no-log", "simulated time"),
    Case("simulate", 1, "{testbed} --scenario {bad_scenario} --steps 5 --no-log", "unknown key 'visitors'"),
    Case("simulate", 1, "{light} --steps 5 --log {not_a_log}", "is not a sculptor log"),
    Case("simulate", 1, "{lamp} --steps 5 --resume {log}", "but of no node of sculpture"),
    Case("simulate", 1, "{rate_one} --steps 5 --no-log", "'rate'"),
    Case("simulate", 2, "{testbed} --links nosuch --steps 5 --no-log", "--links: error[E213]"),
    Case("simulate", 2, "{light} --scenario nosuch --steps 5 --no-log", "no scenario 'nosuch'"),
    Case("simulate", 2, "{light} --steps 5 --log {out}/x.sqlite --no-log", "contradict each other"),
    Case("analyze", 0, "{log}", "total activation"),
    Case("analyze", 1, "{not_a_log}", "is not a sculptor log"),
    Case("analyze", 2, "{log} --trigger 1s --from 0s", "not both"),
    Case("plot", 0, "{log} --kind activation -o {out}/a.png", "wrote"),
    Case("plot", 1, "{not_a_log} --kind activation -o {out}/a.png", "is not a sculptor log"),
    Case("plot", 1, "{log} --kind activation -o {out}/no/such/folder/a.png", "cannot write"),
    Case("plot", 2, "{log} --kind activation -o {out}/a.jpg", "cannot draw a .jpg file"),
    Case("export", 0, "{log} -o {out}/ticks.csv", "exported"),
    Case("export", 1, "{not_a_log}", "is not a sculptor log"),
    Case("export", 1, "{log} -o {out}/no/such/folder/ticks.csv", "cannot write"),
    Case("export", 2, "{log} --format xml", "Invalid value for '--format'"),
    Case("devices", 0, "--port {pty}", "2.0.0", board=True),
    Case("devices", 0, "--udev {testbed}", 'SYMLINK+="sculptor-'),
    Case("devices", 1, "--port {absent}", "no such file or directory"),
    Case("devices", 1, "--port /dev/null", "/dev/null is not a serial port"),
    Case("devices", 2, "--udev {out}/none.sculpt", "does not exist"),
    Case("poke", 0, "{pty} pwm2 0.5 --kind led --hold 0.1s", "port 2", board=True),
    Case("poke", 1, "{absent} pwm2 0.5 --kind led", "cannot open port"),
    Case("poke", 2, "{absent} pwm2 0.5", "pass --kind"),
    Case("poke", 2, "{absent} pwm2 1.5 --kind led", "1.5 is not in the range"),
    Case("poke", 2, "nosuch led 0.5 -f {testbed}", "unknown board 'nosuch'"),
    Case("sample", 0, "{pty} -n 2 --interval 10ms", "port26", board=True),
    Case("sample", 1, "{absent}", "cannot open port"),
    Case("sample", 2, "{absent} --count 0", "'--count'"),
    Case("layout show", 0, "{pty}", "layout (", board=True),
    Case("layout show", 1, "{absent}", "cannot open port"),
    Case("layout show", 2, "", "Missing argument 'BOARD'"),
    Case("layout write", 0, "{pty} --default", "layout (", board=True),
    Case("layout write", 1, "{absent} --default", "cannot open port"),
    Case("layout write", 2, "{absent} --free 0-7 --default", "exactly one of"),
    Case("run", 0, "{on_board} --duration 1s --no-live --no-log", "node ticks", board=True),
    Case("run", 1, "{unplugged} --duration 1s --no-live --no-log", "board teensy"),
    Case("run", 2, "{light} --log {out}/y.sqlite --no-log", "contradict each other"),
    Case("run", 2, "{testbed} --links nosuch --no-live --no-log", "--links: error[E213]"),
]


def _invoke(args: list[str]):
    return CliRunner().invoke(main, args)


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    """The files the cases name: examples, broken and foreign files, and a short log of the single light."""
    tmp = tmp_path_factory.mktemp("exit-codes")
    light = (EXAMPLES / "single_light.sculpt").read_text()
    made = {
        "broken": 'sculpture "x"\nboard b { protocol = 2 }\nnode n : light { period = }\n',
        "unformatted": light.replace("period = 50 ms", "period =   50 ms"),
        "lamp": light.replace("node light :", "node lamp :"),
        "rate_one": LEARNING_LIGHT.format(port="/dev/null").replace("rate = 0.5", "rate = 1"),
        "unplugged": LIGHT.format(port=tmp / "unplugged-board"),
        "bad_scenario": "[visitors]\nx = 1\n",
        "not_a_log": "a note, not a log\n",
    }
    paths = {name: tmp / f"{name}.{'toml' if name == 'bad_scenario' else 'txt' if name == 'not_a_log' else 'sculpt'}"
             for name in made}
    for name, text in made.items():
        paths[name].write_text(text)
    (tmp / "elsewhere").mkdir()
    shutil.copy(EXAMPLES / "testbed.sculpt", tmp / "elsewhere" / "copied.sculpt")
    (tmp / "out").mkdir()
    log = tmp / "light.sqlite"
    made_log = _invoke(["simulate", str(EXAMPLES / "single_light.sculpt"), "--steps", "50", "--log", str(log)])
    assert made_log.exit_code == 0, made_log.output
    return {**{k: str(v) for k, v in paths.items()}, "testbed": str(EXAMPLES / "testbed.sculpt"),
            "light": str(EXAMPLES / "single_light.sculpt"), "copied": str(tmp / "elsewhere" / "copied.sculpt"),
            "log": str(log), "out": str(tmp / "out"), "absent": str(tmp / "no-such-port")}


@pytest.fixture(scope="module")
def firmware():
    return firmware_binary()


@pytest.mark.parametrize("case", CASES, ids=str)
def test_exit_code(case: Case, files, request, tmp_path):
    names = dict(files)
    if case.board:
        board = start_board(request.getfixturevalue("firmware"), "b0")
        request.addfinalizer(board.stop)
        on_board = tmp_path / "on_board.sculpt"
        on_board.write_text(LIGHT.format(port=board.pty))
        names.update(pty=board.pty, on_board=str(on_board))
    result = _invoke([*case.command.split(), *shlex.split(case.args.format(**names))])
    assert result.exit_code == case.code, result.output
    assert case.says in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    assert "Traceback" not in result.output


def _commands(group: click.Group, prefix: str = "") -> list[str]:
    """Every command's full name, subcommands of groups such as `layout` included."""
    ctx = click.Context(group)
    names = []
    for name in group.list_commands(ctx):
        command = group.get_command(ctx, name)
        names += _commands(command, f"{prefix}{name} ") if isinstance(command, click.Group) else [prefix + name]
    return names


def test_every_command_has_a_case_for_each_exit_code():
    assert {c.split()[0] for c in _commands(main)} == set(COMMANDS)
    covered = {(c.command, c.code) for c in CASES}
    missing = [(command, code) for command in _commands(main) for code in (0, 1, 2) if (command, code) not in covered]
    assert not missing, missing


def test_devices_lists_what_answered_before_the_port_that_did_not(files, firmware):
    board = start_board(firmware, "b0")
    try:
        result = _invoke(["devices", "--port", board.pty, "--port", files["absent"]])
    finally:
        board.stop()
    assert result.exit_code == 1, result.output
    assert board.pty in result.stdout and "2.0.0" in result.stdout and files["absent"] not in result.stdout
    assert f"error: board {files['absent']}: cannot open port {files['absent']}" in result.stderr
    assert "hint: give the port of a board that runs sculptor's firmware" in result.stderr
