"""A snapshot round is all or nothing (issue 20: when the disk filled during a snapshot, only 37 of
60 nodes had one): a round cut short leaves every node's previous snapshot, for readers and --resume.

Both tests cut a real round short in a child process (``round_writer.py``) writing a real log: by a
file-size limit (RLIMIT_FSIZE, inherited by the writer process; it stands in for a full disk, which
a test cannot mount, as in ``test_disk_full.py``), and by ``kill -9`` of the run while its writer
process lives on and stores what it received.
"""

from __future__ import annotations

import os
import resource
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from sculptor.record import LogReader, Recorder, SessionInfo

ROOT = Path(__file__).resolve().parents[2]
CHILD = Path(__file__).with_name("round_writer.py")
NODES = [f"c{i // 12}.n{i % 12}" for i in range(60)]
#: Bytes the log and its WAL may each grow to: the first round fits, the second (60 x 256 KiB) cannot.
LIMIT = 4 * 2**20


def _limit_file_size() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, LIMIT))


def _child(mode: str, log: Path, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(CHILD), mode, str(log)], stdout=subprocess.PIPE, text=True,
                            cwd=ROOT, **kw)


def _visible_rounds(log: Path) -> list[tuple[float, int]]:
    """(time, nodes) of the snapshots a reader sees, the way any other program would read them."""
    with sqlite3.connect(f"file:{log}?mode=ro", uri=True, timeout=5) as db:
        return db.execute("SELECT time, count(*) FROM snapshots GROUP BY time ORDER BY time").fetchall()


def _assert_first_round_is_what_resume_gets(log: Path) -> None:
    with sqlite3.connect(f"file:{log}?mode=ro", uri=True) as db:
        assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert _visible_rounds(log) == [(120.0, 60)]
    with LogReader(log) as reader:
        snaps = reader.latest_snapshots()
    with Recorder.resume(log, SessionInfo(source="resumed")) as rec:
        assert rec.resumed_from == 1 and rec.snapshots.keys() == snaps.keys() == set(NODES)
        for k, node in enumerate(NODES):
            snap = rec.snapshots[node]
            assert (snap.time, snap.meta) == (120.0, {"round": 1, "k": k}), node
            np.testing.assert_array_equal(snap.arrays["w"], np.full(16, float(k)))


def test_a_round_the_full_disk_cuts_short_leaves_the_previous_round_whole(tmp_path):
    log = tmp_path / "run.sqlite"
    proc = _child("full", log, preexec_fn=_limit_file_size)
    out, _ = proc.communicate(timeout=120)
    last = out.strip().splitlines()[-1]
    assert last.startswith("failed ") and "recording failed" in last, out
    sent = int(last.split()[1])
    assert 0 < sent < 60, out  # the writer failed in the middle of the round, not before or after it
    _assert_first_round_is_what_resume_gets(log)


def _wait_gone(pid: int, timeout: float = 30.0) -> None:
    """Until process ``pid`` has exited (a zombie whose parent was killed counts as gone)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return
        if state in ("Z", "X"):
            return
        time.sleep(0.05)
    raise AssertionError(f"writer {pid} still running")


def test_a_run_killed_in_the_middle_of_a_round_leaves_the_previous_round_whole(tmp_path):
    log = tmp_path / "run.sqlite"
    proc = _child("kill", log)
    try:
        writer = int(proc.stdout.readline().split()[1])
        assert proc.stdout.readline().split() == ["sent", "37"]
        time.sleep(1.0)  # four of the writer's commit intervals: a partial round would be committed by now
        assert _visible_rounds(log) == [(120.0, 60)]  # none of the 37 states is visible while the round is open
        proc.send_signal(signal.SIGKILL)  # the run only: its writer stores what it received and exits
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    _wait_gone(writer)
    with LogReader(log) as reader:
        assert reader.query("SELECT count(*) FROM ticks") == [(600,)]  # what came before the round is kept
    _assert_first_round_is_what_resume_gets(log)
