"""`sculptor simulate` through click's CliRunner: output, recording, and clear errors."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
from click.testing import CliRunner

from sculptor.cli import main
from tests.interrupt import default_sigint

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
PRESCRIBED = str(EXAMPLES / "prescribed.sculpt")


def _run(*args):
    return CliRunner().invoke(main, ["simulate", *args])


def test_simulate_prints_a_summary_table_on_stdout():
    r = _run(PRESCRIBED, "--duration", "30s", "--no-log", "--seed", "3")
    assert r.exit_code == 0, r.stderr
    assert "simulated time" in r.stdout and "30.0 s" in r.stdout
    assert "prescribed 3" in r.stdout
    assert "Traceback" not in r.stderr


def test_simulate_records_into_the_log_it_names(tmp_path):
    log = tmp_path / "run.sqlite"
    r = _run(PRESCRIBED, "--steps", "4", "--log", str(log))
    assert r.exit_code == 0, r.stderr
    assert f"log: {log} (session 1)" in r.stdout
    with sqlite3.connect(log) as db:
        assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        tables = {row[0] for row in db.execute("select name from sqlite_master where type='table'")}
    assert tables  # the recorder's schema is its own; the file is a valid, written database


def test_bad_options_give_clear_messages_not_tracebacks(tmp_path):
    cases = [
        ((PRESCRIBED, "--speed", "fast"), "max, realtime or xN"),
        ((PRESCRIBED, "--scenario", "nowhere", "--no-log"), "shipped scenarios: "),
        ((PRESCRIBED, "--duration", "10s", "--steps", "3"), "not both"),
        ((PRESCRIBED, "--duration", "ten"), "not a duration"),
        ((PRESCRIBED, "--duration", "0s"), "longer than zero"),
        ((PRESCRIBED, "--steps", "0"), "--steps"),
        ((PRESCRIBED, "--seed", "-1"), "'--seed': -1 is not in the range 0<=x<="),
        ((PRESCRIBED, "--seed", str(2**64), "--log", str(tmp_path / "seed.sqlite")), "'--seed': 18446744073709551616"),
    ]
    for args, message in cases:
        r = _run(*args)
        assert r.exit_code == 2, (args, r.stdout, r.stderr)
        assert message in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "seed.sqlite").exists()  # refused before anything was written


def test_a_sculpt_file_with_errors_shows_its_diagnostics(tmp_path):
    bad = tmp_path / "bad.sculpt"
    bad.write_text('sculpture "x"\nboard b { protocol = 1 }\nnode n : light { period = }\n')
    r = _run(str(bad), "--no-log")
    assert r.exit_code == 1
    assert "bad.sculpt:3" in r.stderr and "Traceback" not in r.stderr


def test_a_scenario_that_names_unknown_sensors_is_refused(tmp_path):
    sc = tmp_path / "sc.toml"
    sc.write_text('[scenario]\nname = "x"\n\n[[object]]\nin_front_of = "c9.nope"\nfrom = "1s"\nuntil = "2s"\n')
    r = _run(PRESCRIBED, "--scenario", str(sc), "--no-log")
    assert r.exit_code == 1 and "c9.nope" in r.stderr and "Traceback" not in r.stderr


def test_ctrl_c_ends_a_run_cleanly(tmp_path):
    """SIGINT to a real-time run: exit code 130, the summary printed, the log intact and closed."""
    import os
    import signal
    import subprocess
    import sys
    import time

    log = tmp_path / "run.sqlite"
    proc = subprocess.Popen(
        [sys.executable, "-c", "from sculptor.cli import main; main()", "simulate", PRESCRIBED, "--speed", "realtime", "--duration", "60s",
         "--log", str(log)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=default_sigint,
    )
    deadline = time.monotonic() + 60
    while not log.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(2.0)
    os.kill(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "interrupted" in stdout and "Traceback" not in stderr
    with sqlite3.connect(log) as db:
        assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"


def test_resume_continues_a_logged_run_as_a_new_session(tmp_path):
    light = str(EXAMPLES / "single_light.sculpt")
    log = tmp_path / "run.sqlite"
    first = _run(light, "--steps", "200", "--log", str(log))
    assert first.exit_code == 0, first.stderr
    again = _run(light, "--steps", "50", "--resume", str(log))
    assert again.exit_code == 0, again.stderr
    assert f"log: {log} (session 2)" in again.stdout


def test_resume_with_a_different_sensor_vector_is_refused(tmp_path):
    light = str(EXAMPLES / "single_light.sculpt")
    log = tmp_path / "run.sqlite"
    assert _run(light, "--steps", "50", "--log", str(log)).exit_code == 0
    # the same node with one more input: its saved engine cannot continue
    text = Path(light).read_text()
    other = tmp_path / "other.sculpt"
    other.write_text(text.replace("ambient_light als", "ir_proximity ir { pin = \"A5\" }\nambient_light als", 1)
                     .replace("inputs = [als]", "inputs = [als, ir]", 1))
    r = _run(str(other), "--steps", "5", "--resume", str(log))
    assert r.exit_code == 1, (r.stdout, r.stderr)
    assert "learnt from 1 sensors but the node now reads 2" in r.stderr and "Traceback" not in r.stderr


LIGHT = EXAMPLES / "single_light.sculpt"


def _light_log(tmp_path) -> Path:
    log = tmp_path / "light.sqlite"
    r = _run(str(LIGHT), "--steps", "50", "--log", str(log))
    assert r.exit_code == 0, r.stderr
    return log


def _sessions(log: Path) -> list[tuple]:
    with sqlite3.connect(f"file:{log}?mode=ro", uri=True) as db:
        return db.execute("SELECT id, links, profile, resumed_from FROM sessions ORDER BY id").fetchall()


def test_an_explicit_log_in_a_missing_folder_is_refused_not_created(tmp_path):
    r = _run(PRESCRIBED, "--steps", "2", "--log", str(tmp_path / "typo" / "dir" / "x.sqlite"))
    assert r.exit_code == 1, r.stdout
    assert "x.sqlite: cannot be created: its folder does not exist" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "typo").exists()


def test_appending_to_a_large_log_says_it_is_checking_it_first(tmp_path):
    """The whole file is checked before a session is appended (~2 s per GB): a run that would
    wait silently says why. A sparse file of that size is no log, so the check then refuses it."""
    big = tmp_path / "week.sqlite"
    with open(big, "wb") as fh:
        fh.truncate(300 * 2**20)
    r = _run(PRESCRIBED, "--steps", "2", "--log", str(big))
    assert f"checking {big} (0.3 GB) before appending to it" in r.stderr
    assert r.exit_code == 1 and "Traceback" not in r.stderr
    small = tmp_path / "day.sqlite"
    assert _run(PRESCRIBED, "--steps", "2", "--log", str(small)).exit_code == 0
    r = _run(PRESCRIBED, "--steps", "2", "--log", str(small))
    assert r.exit_code == 0 and "checking" not in r.stderr


def test_the_default_log_gets_its_folders(tmp_path):
    r = CliRunner().invoke(main, ["simulate", PRESCRIBED, "--steps", "2"], env={"XDG_DATA_HOME": str(tmp_path / "data")})
    assert r.exit_code == 0, r.stderr
    logs = list((tmp_path / "data" / "sculptor" / "runs").glob("prescribed-*.sqlite"))
    assert len(logs) == 1 and f"log: {logs[0]} (session 1)" in r.stdout


@pytest.mark.parametrize("command", ["simulate", "run"])
@pytest.mark.parametrize("extra, message", [
    (["--log", "other.sqlite"], "drop --log"),
    (["--no-log"], "drop --no-log"),
])
def test_resume_with_log_or_no_log_is_refused(tmp_path, command, extra, message):
    log = _light_log(tmp_path)
    before = log.read_bytes()
    args = [command, str(LIGHT), "--resume", str(log), *[str(tmp_path / a) if a.endswith(".sqlite") else a
                                                        for a in extra]]
    r = CliRunner().invoke(main, args + (["--steps", "5"] if command == "simulate" else ["--no-live"]))
    assert r.exit_code == 2 and message in r.stderr and "Traceback" not in r.stderr, r.output
    assert log.read_bytes() == before and not (tmp_path / "other.sqlite").exists()


def test_log_with_no_log_is_refused(tmp_path):
    r = _run(PRESCRIBED, "--steps", "2", "--no-log", "--log", str(tmp_path / "x.sqlite"))
    assert r.exit_code == 2 and "--no-log and --log contradict each other" in r.stderr
    assert not (tmp_path / "x.sqlite").exists()


def _renamed(tmp_path, text: str, port: str | None = None) -> Path:
    sculpt = tmp_path / "renamed.sculpt"
    if port is not None:
        text = text.replace('serial = "1000001"', f'port = "{port}"')
    sculpt.write_text(text)
    return sculpt


def test_resuming_another_sculptures_log_is_refused_and_leaves_it_alone(tmp_path):
    log = _light_log(tmp_path)
    before = log.read_bytes()
    other = _renamed(tmp_path, LIGHT.read_text().replace("node light :", "node lamp :"))
    r = _run(str(other), "--steps", "5", "--resume", str(log))
    assert r.exit_code == 1, r.stdout
    assert "holds engine snapshots of light but of no node of sculpture 'Single Light node (thesis 5.1)'\n" in r.stderr
    assert "hint: Resume from a log of this sculpture" in r.stderr and "Traceback" not in r.stderr
    assert log.read_bytes() == before and len(_sessions(log)) == 1


def test_run_refuses_another_sculptures_log_before_touching_boards(tmp_path):
    log = _light_log(tmp_path)
    before = log.read_bytes()
    other = _renamed(tmp_path, LIGHT.read_text().replace("node light :", "node lamp :"), port="/dev/sculptor-none")
    r = CliRunner().invoke(main, ["run", str(other), "--duration", "1s", "--no-live", "--resume", str(log)])
    assert r.exit_code == 1 and "but of no node of sculpture" in r.stderr, r.output
    assert log.read_bytes() == before


def test_resume_names_the_nodes_that_start_fresh(tmp_path):
    log = _light_log(tmp_path)
    text = LIGHT.read_text()
    start = text.index("node light :")
    second = text[start:text.index("\n}\n", start) + 3].replace("node light :", "node light2 :")
    more = _renamed(tmp_path, text.replace("high_power_led led {", 'high_power_led led2 { pin = "pwm1" }\n'
                                            "high_power_led led {") + second.replace("output = led", "output = led2"))
    r = _run(str(more), "--steps", "5", "--resume", str(log))
    assert r.exit_code == 0, r.stderr
    assert f"note: {log} holds no engine snapshot of light2; these nodes start with new engines" in r.stderr
    assert [s[3] for s in _sessions(log)] == [None, 1]


def test_sessions_store_the_link_set_and_profile_compiled_with(tmp_path):
    log = tmp_path / "testbed.sqlite"
    testbed = str(EXAMPLES / "testbed.sculpt")
    assert _run(testbed, "--duration", "0.5s", "--log", str(log)).exit_code == 0  # the default link set
    assert _run(testbed, "--duration", "0.5s", "--log", str(log), "--links", "random_mode",
                "--profile", "low_sensitivity").exit_code == 0
    assert [s[1:3] for s in _sessions(log)] == [("spatial", None), ("random_mode", "low_sensitivity")]


def test_resuming_a_log_that_holds_no_engine_state_says_what_to_do_instead(tmp_path):
    """A log with a session but no snapshot at all (its run killed before anything was committed, or
    written by a sculptor that saved no start state) has nothing to continue: the hint says to drop
    --resume and record into the same file with --log (issue 20: it said "resume from a log of this sculpture")."""
    from sculptor.record import Recorder, SessionInfo

    log = tmp_path / "empty.sqlite"
    Recorder.create(log, SessionInfo(source=LIGHT.read_text())).close()
    before = log.read_bytes()
    r = _run(str(LIGHT), "--steps", "5", "--resume", str(log))
    assert r.exit_code == 1, r.stdout
    assert f"error: {log}: holds no engine state to resume from: no run in it saved a snapshot" in r.stderr
    assert f"hint: There is nothing to continue: drop --resume and run with --log {log} instead" in r.stderr
    assert "Resume from a log of this sculpture" not in r.stderr and "Traceback" not in r.stderr
    assert log.read_bytes() == before
    again = _run(str(LIGHT), "--steps", "5", "--log", str(log))  # the hint's command works
    assert again.exit_code == 0, again.stderr
    assert [s[3] for s in _sessions(log)] == [None, None]
