"""kill -9 of a running `sculptor simulate --log`, then `--resume`: the log survives and learning continues.

The simulation runs paced at x50 so the moment of the kill maps to a
simulated time: a reader polls the committed rows while it runs, which
bounds when simulated time 0 was (on the wall clock) from above; from that,
the simulated time reached at the kill is bounded from below, and the file
must hold every tick up to one wall second (50 simulated seconds) before it.
"""

from __future__ import annotations

import json
import os
import random
import re
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sculptor.cbla import CBLAEngine
from sculptor.lang import compile_file
from sculptor.record import LogReader, latest_snapshots
from sculptor.runtime.recording import open_recording
from tests.interrupt import default_sigint

ROOT = Path(__file__).resolve().parents[2]
SCULPT = ROOT / "examples" / "single_light.sculpt"
SCULPTOR = Path(sys.executable).with_name("sculptor")
SPEED = 50.0
PERIOD = 0.05  # the light node's period in single_light.sculpt


def _committed(path: Path) -> float | None:
    """Largest committed tick time, read the way any other reader would."""
    try:
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=1)
        (top,), = conn.execute("SELECT max(time) FROM ticks").fetchall()
        conn.close()
        return top
    except sqlite3.Error:
        return None  # not created yet


def _kill_while_running(log: Path, run_for: float) -> tuple[float, list[tuple[float, float]]]:
    proc = subprocess.Popen([str(SCULPTOR), "simulate", str(SCULPT), "--log", str(log), "--seed", "1",
                             "--speed", f"x{SPEED:g}", "--duration", "100000s"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    polls: list[tuple[float, float]] = []
    deadline = time.monotonic() + 60
    first = None
    while time.monotonic() < deadline:
        now = time.monotonic()
        top = _committed(log) if log.exists() else None
        if top is not None:
            polls.append((now, top))
            first = first or now
            if now - first >= run_for:
                break
        time.sleep(0.05)
    killed = time.monotonic()
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert polls, "the simulation never committed a row"
    return killed, polls


@pytest.mark.parametrize("seed", [11, 12])
def test_kill_9_of_simulate_then_resume(tmp_path, seed):
    log = tmp_path / "run.sqlite"
    killed, polls = _kill_while_running(log, random.Random(seed).uniform(3.0, 4.5))
    conn = sqlite3.connect(log)
    assert conn.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
    conn.close()
    with LogReader(log) as reader:
        (count, top), = reader.query("SELECT count(*), max(time) FROM ticks WHERE session = 1")
        assert reader.session(1).ended is None
        # a paced run that falls behind skips ticks and says so in an overrun event
        skipped = sum(json.loads(d)["missed"] for d, in reader.query(
            "SELECT data FROM events WHERE kind = 'overrun' AND source LIKE 'nodes@%' AND time <= ?", (top,)))
    # sim time 0 was at wall time <= w - c/SPEED for every poll, so at the kill the run had reached at least:
    reached = max(SPEED * (killed - w) + c for w, c in polls)
    assert top >= reached - SPEED * 1.0 - PERIOD, (top, reached)
    assert count == round(top / PERIOD) + 1 - skipped  # no tick missing up to the last one kept

    snaps = latest_snapshots(log)
    assert set(snaps) == {"light"}, "a snapshot every 120 simulated s should exist by now"
    _assert_resume_restores_the_snapshots(log, tmp_path / "copy.sqlite", snaps)
    saved = {n: CBLAEngine.from_state(s.meta, s.arrays).regions() for n, s in snaps.items()}
    resumed = subprocess.run([str(SCULPTOR), "simulate", str(SCULPT), "--resume", str(log), "--seed", "2",
                              "--duration", "2s"], capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert "session 2" in resumed.stdout
    with LogReader(log) as reader:
        assert reader.session(2).resumed_from == 1
        for node, regions in saved.items():
            (region, count, value), = reader.query(
                "SELECT t.region, t.regions, t.action_value FROM ticks t JOIN nodes n ON n.id = t.node"
                " WHERE t.session = 2 AND n.name = ? ORDER BY t.time LIMIT 1", (node,))
            by_id = {r.id: r for r in regions}
            assert count == len(regions) and region in by_id, node  # a fresh engine would have one region, id 0
            assert value == pytest.approx(by_id[region].action_value), node


def _assert_resume_restores_the_snapshots(log: Path, copy: Path, snaps: dict) -> None:
    """The engines `--resume` hands the run (the library call `simulate` makes) are those of the last snapshots.

    Checked on a copy, so the resumed run below is still session 2 of the log.
    """
    src = sqlite3.connect(log)
    dst = sqlite3.connect(copy)
    src.backup(dst)
    src.close()
    dst.close()
    graph = compile_file(str(SCULPT)).graph
    recording = open_recording(SCULPT, graph, seed=2, backend="sim", resume=copy)
    recording.recorder.close()
    assert set(recording.learners) == set(snaps) and recording.fresh == [] and recording.stray == []
    for node, snap in snaps.items():
        engine = recording.learners[node]
        saved = CBLAEngine.from_state(snap.meta, snap.arrays)
        assert [(r.id, r.n_exemplars, r.mean_error, r.action_value) for r in engine.regions()] == \
            [(r.id, r.n_exemplars, r.mean_error, r.action_value) for r in saved.regions()], node
        for mine, theirs in zip(engine.regions(), saved.regions()):
            np.testing.assert_array_equal(mine.lo, theirs.lo)
            np.testing.assert_array_equal(mine.hi, theirs.hi)
        meta, arrays = engine.get_state()
        assert json.loads(json.dumps(meta)) == snap.meta, node
        assert set(arrays) == set(snap.arrays), node
        for name, array in arrays.items():
            np.testing.assert_array_equal(array, snap.arrays[name], err_msg=f"{node}: {name}")


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)],
                         ids=["ctrl-c", "sigterm", "sighup"])
def test_ctrl_c_sigterm_or_sighup_ends_the_session_cleanly(tmp_path, signum, code):
    """Ctrl-C and a closed terminal's SIGHUP reach the terminal's foreground group, `systemctl stop`'s
    SIGTERM every process of the service: each ends the run cleanly, the writer finishing its
    work, with every row and the exit snapshot."""
    log = tmp_path / "run.sqlite"
    proc = subprocess.Popen([str(SCULPTOR), "simulate", str(SCULPT), "--log", str(log), "--speed", "x20",
                             "--duration", "100000s"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, preexec_fn=default_sigint)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (log.exists() and _committed(log)):
            time.sleep(0.05)
        time.sleep(0.5)
        os.killpg(proc.pid, signum)  # to the whole group, the writer process too
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:  # a failed wait must not leave a 100000 s run behind
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == code, stderr
    assert b"Traceback" not in stderr and b"recording failed" not in stderr
    with LogReader(log) as reader:
        s = reader.session(1)
        assert s.ended is not None  # the recorder was closed: every row written, the session ended
        assert reader.query("SELECT count(*) FROM ticks")[0][0] > 0
        assert "light" in reader.latest_snapshots()  # the exit snapshot


TESTBED = ROOT / "examples" / "testbed.sculpt"


@pytest.mark.parametrize("seed", range(4))
def test_after_ctrl_c_the_summary_counts_the_ticks_the_log_holds(tmp_path, seed):
    """Ctrl-C at a random moment of the test bed's run (rate groups of 12 to 24 nodes): the summary's
    node ticks are the rows in the log (issue 18, defect 11: 835 reported, 828 stored)."""
    log = tmp_path / "run.sqlite"
    delay = random.Random(seed).uniform(0.2, 1.5)
    proc = subprocess.Popen([str(SCULPTOR), "simulate", str(TESTBED), "--log", str(log), "--duration", "100000s"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                            preexec_fn=default_sigint)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (log.exists() and _committed(log)):
            time.sleep(0.02)
        time.sleep(delay)
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, stderr
    reported = re.search(r"node ticks\W+([\d,]+)", stdout.decode())
    assert reported, stdout.decode()
    with LogReader(log) as reader:
        assert reader.session(1).ended is not None
        stored = reader.query("SELECT count(*) FROM ticks WHERE session = 1")[0][0]
    assert int(reported.group(1).replace(",", "")) == stored, f"SIGINT {delay:.2f} s after the first commit"


def test_a_run_killed_before_its_first_periodic_snapshot_can_be_resumed(tmp_path):
    """kill -9 of the test bed long before its first periodic round (120 s of run time, 12 wall seconds
    at x10): the start round holds every engine as it began, so --resume continues from it (issue 20:
    such a log could not be resumed)."""
    log = tmp_path / "run.sqlite"
    proc = subprocess.Popen([str(SCULPTOR), "simulate", str(TESTBED), "--log", str(log), "--speed", "x10",
                             "--duration", "100000s"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (log.exists() and _committed(log)):
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the run and its writer
        proc.wait()
    learners = sorted(n.name for n in compile_file(str(TESTBED)).graph.nodes if n.cbla is not None)
    with LogReader(log) as reader:
        assert reader.session(1).ended is None
        (top,), = reader.query("SELECT max(time) FROM ticks")
        assert 0 < top < 120.0  # killed before any periodic round
        snaps = reader.latest_snapshots()
    assert sorted(snaps) == learners and {(s.time, s.session) for s in snaps.values()} == {(0.0, 1)}
    resumed = subprocess.run([str(SCULPTOR), "simulate", str(TESTBED), "--resume", str(log), "--duration", "2s"],
                             capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert "session 2" in resumed.stdout and "start with new engines" not in resumed.stderr
    with LogReader(log) as reader:
        assert reader.session(2).resumed_from == 1
        # the resumed session saves no start round of its own (its engines' state is session 1's),
        # and its end round holds every engine
        assert {(s.time, s.session) for s in reader.latest_snapshots().values()} == {(2.0, 2)}
        assert reader.query("SELECT count(*) FROM snapshots WHERE session = 2") == [(len(learners),)]
