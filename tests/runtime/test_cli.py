"""`sculptor simulate` through click's CliRunner: output, recording, and clear errors."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from click.testing import CliRunner

from sculptor.cli import main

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
    ]
    for args, message in cases:
        r = _run(*args)
        assert r.exit_code == 2, (args, r.stdout, r.stderr)
        assert message in r.stderr and "Traceback" not in r.stderr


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
    assert r.exit_code == 2 and "c9.nope" in r.stderr and "Traceback" not in r.stderr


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
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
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
    assert r.exit_code == 2, (r.stdout, r.stderr)
    assert "learnt from 1 sensors but the node now reads 2" in r.stderr and "Traceback" not in r.stderr
