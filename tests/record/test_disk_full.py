"""The log's disk fills up during a run: the run stops saying why and what to do, and keeps what it wrote.

A real full disk needs a small file system to be mounted, which a test
cannot do; a file-size limit (RLIMIT_FSIZE, inherited by the writer
process) makes SQLite's writes fail the same way, through the real
recorder, writer and CLI.
"""

from __future__ import annotations

import resource
import sqlite3
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCULPTOR = Path(sys.executable).with_name("sculptor")
#: Bytes any one file (the log, its WAL) may grow to: at full speed 2-3 wall seconds of the test bed,
#: so several commits come first (with 2 MiB the first 0.25 s could fill it, still uncommitted).
LIMIT = 16 * 2**20


def _limit_file_size() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, LIMIT))


def test_a_run_whose_log_cannot_grow_stops_with_the_reason_and_keeps_its_rows(tmp_path):
    log = tmp_path / "run.sqlite"
    proc = subprocess.run([str(SCULPTOR), "simulate", str(ROOT / "examples" / "testbed.sculpt"), "--duration", "1h",
                           "--log", str(log)], capture_output=True, text=True, timeout=300,
                          preexec_fn=_limit_file_size)
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    message = proc.stderr.strip().splitlines()[-1]
    # the writer's reason (SQLite's "disk I/O error" for a file over the limit), not just its exit status
    assert message.startswith(f"error: the run stopped: {log}: recording failed: OperationalError: disk I/O error")
    assert "free some space or record elsewhere with --log" in message
    with sqlite3.connect(f"file:{log}?mode=ro", uri=True) as db:
        assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        count, last = db.execute("SELECT count(*), max(time) FROM ticks").fetchone()
    # what was committed before the disk filled is there (how much, between the database and its
    # WAL, depends on when the checkpoints ran)
    assert count > 20_000 and last > 300.0
