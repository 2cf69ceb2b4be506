"""kill -9 at random moments: the file opens, is intact, and has every row older than a second.

The whole process group is killed, so the writer process dies with the
recorder and only what it had committed survives.
"""

from __future__ import annotations

import os
import random
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from sculptor.record import LogReader, Recorder, SessionInfo
from sculptor.record.writer import Checkpointer

WRITER = Path(__file__).with_name("crash_writer.py")


def _run_and_kill(path: Path, after: float) -> list[tuple[int, float]]:
    proc = subprocess.Popen([sys.executable, str(WRITER), str(path)], stdout=subprocess.PIPE, text=True,
                            start_new_session=True)
    progress: list[tuple[int, float]] = []

    def read() -> None:
        for line in proc.stdout:
            if line.endswith("\n"):  # the last line may be cut by the kill
                i, t = line.split()
                progress.append((int(i), float(t)))

    reader = threading.Thread(target=read)
    reader.start()
    try:
        deadline = time.monotonic() + 20
        while not progress and time.monotonic() < deadline:  # started recording
            time.sleep(0.01)
        assert progress, "the writer never started"
        time.sleep(after)
    finally:
        killed_at = time.monotonic()
        os.killpg(proc.pid, signal.SIGKILL)  # the recording process and its writer process together
        proc.wait()
        reader.join()
    return [(i, t) for i, t in progress if t <= killed_at - 1.0], killed_at


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_kill_9_loses_at_most_the_last_second(tmp_path, seed):
    after = random.Random(seed).uniform(1.2, 3.0)
    path = tmp_path / "crash.sqlite"
    old_enough, _ = _run_and_kill(path, after)
    assert old_enough, "no progress reported more than a second before the kill"
    must_have = old_enough[-1][0]  # every tick up to this index was submitted > 1 s before the kill
    conn = sqlite3.connect(path)
    assert conn.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
    conn.close()
    with LogReader(path) as log:
        (count, top), = log.query("SELECT count(*), max(time) FROM ticks")
        assert count >= must_have + 1
        assert log.query("SELECT count(*) FROM ticks WHERE time <= ?", (must_have * 0.01 + 1e-9,)) == [(must_have + 1,)]
        assert log.session().ended is None  # the crash left it open
        assert log.latest_snapshots()


def _append_commits(path, commits: int, pause: float, checkpointed: bool = False) -> int:
    """Append ``commits`` transactions of ~200 KB to a WAL-mode file with automatic checkpoints off;
    the -wal file's largest size seen. ``checkpointed``: after each commit, wait (2 s at most) until
    the database file has grown, so a slow machine's late checkpointer thread still gets its turn."""
    conn = sqlite3.connect(path, isolation_level=None)
    conn.execute("PRAGMA journal_mode = WAL")
    conn.execute("PRAGMA wal_autocheckpoint = 0")
    conn.execute("CREATE TABLE IF NOT EXISTS t (b BLOB)")
    largest = 0
    for _ in range(commits):
        before = os.path.getsize(path)
        conn.execute("BEGIN")
        conn.executemany("INSERT INTO t VALUES (?)", [(os.urandom(2000),)] * 100)
        conn.execute("COMMIT")
        largest = max(largest, os.path.getsize(f"{path}-wal"))
        time.sleep(pause)
        end = time.monotonic() + 2.0
        while checkpointed and os.path.getsize(path) <= before and time.monotonic() < end:
            time.sleep(0.005)
    conn.close()
    return largest


def test_the_writers_checkpoints_keep_the_wal_small_without_waiting_in_a_commit(tmp_path):
    """The writer turns SQLite's in-commit checkpoints off; its Checkpointer thread must still copy
    the WAL into the database, or the WAL would grow as large as the log (4 MB here)."""
    unchecked = _append_commits(tmp_path / "alone.sqlite", 20, 0.03)
    checkpointer = Checkpointer(str(tmp_path / "checked.sqlite"), every=0.02)
    try:
        checked = _append_commits(tmp_path / "checked.sqlite", 20, 0.03, checkpointed=True)
    finally:
        checkpointer.close()
    assert unchecked > 4_000_000 and checked < unchecked / 4
    with sqlite3.connect(tmp_path / "checked.sqlite") as db:
        assert db.execute("SELECT count(*) FROM t").fetchone()[0] == 2000
        assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"


def test_a_writer_that_always_has_a_transaction_open_still_starts_the_wal_afresh(tmp_path, make_tick):
    """Rows arrive every few ms while the writer commits every 0.2 s, so a transaction is open
    almost all the time and the Checkpointer's thread alone never lets SQLite restart the WAL:
    it grew as large as the log. With the writer's own full checkpoint every 0.3 s, the -wal
    file stays at a few restarts' worth of rows: under a quarter of the log after 4 s."""
    path = tmp_path / "busy.sqlite"
    rec = Recorder.create(path, SessionInfo(source="busy writer"), batch_size=16, commit_interval=0.2, wal_restart=0.3)
    largest, i, start = 0, 0, time.monotonic()
    while time.monotonic() - start < 4.0:
        rec.tick(make_tick(i * 0.01, f"c1.n{i % 20}", (i % 100) / 100, sensors=[0.5] * 40))
        i += 1
        if i % 16 == 0:
            wal = Path(f"{path}-wal")
            largest = max(largest, wal.stat().st_size if wal.exists() else 0)
            time.sleep(max(0.0, start + i / 3000 - time.monotonic()))  # ~3,000 rows a second
    rec.close()
    assert i > 3000
    assert os.path.getsize(path) > 2_000_000  # ~600 bytes a row
    assert largest < os.path.getsize(path) / 4
    with LogReader(path) as log:
        assert log.query("SELECT count(*) FROM ticks") == [(i,)]
