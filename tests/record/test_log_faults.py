"""`simulate --log` and `--resume` on a damaged log, and on a full disk: one clear error naming the file and the fix.

Found by a user (issue 20): a log whose pages were overwritten made both print
SQLite's raw integrity-check lines ("Page 1963: btreeInitPage() returns error
code 11", one `error:` line each), and a full disk made `--resume` call a sound
file "corrupted or unreadable ... restore it from a backup". Every SQLite
failure now goes through one mapping (sculptor.record.errors.sqlite_failure).
"""

from __future__ import annotations

import errno
import sqlite3

import pytest

from sculptor.record.errors import sqlite_failure

from tests.logfaults import (ROOT, copy_of, damage_late_tick_pages, invoke, leaf_pages, overwrite_pages,
                             recorded_run, truncate)

TESTBED = ROOT / "examples" / "testbed.sculpt"
LIGHT = ROOT / "examples" / "single_light.sculpt"


@pytest.fixture(scope="module")
def run_log(tmp_path_factory):
    return recorded_run(tmp_path_factory.mktemp("run") / "run.sqlite")


def _every_other_page(log):
    """Garbage over every other leaf page of every table and index (the file's first page left alone)."""
    pages = [p for p in leaf_pages(log, ("ticks", "ticks_by_time", "tick_blocks", "snapshots", "snapshot_arrays"))
             if p > 1]
    overwrite_pages(log, pages[::2])
    return log


def _only_late_tick_pages(log):
    return damage_late_tick_pages(log)


@pytest.mark.parametrize("damage", [_every_other_page, _only_late_tick_pages, truncate],
                         ids=["pages", "late-tick-pages", "truncated"])
@pytest.mark.parametrize("option", ["--log", "--resume"])
def test_a_damaged_log_is_refused_in_words(run_log, tmp_path, damage, option):
    log = damage(copy_of(run_log, tmp_path / "damaged.sqlite"))
    before, beside = log.read_bytes(), sorted(tmp_path.iterdir())
    result = invoke("simulate", LIGHT, "--steps", "5", option, log)
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output and isinstance(result.exception, SystemExit)
    lines = result.stderr.splitlines()
    assert len(lines) == 2, lines  # one error line, one hint: never SQLite's list of pages, one line each
    error, hint = lines
    assert error.startswith(f"error: {log}: is damaged (SQLite: ") and error.endswith(")")
    assert hint == ("hint: Restore it from a backup, or record into a new log with --log NEW.sqlite (whose nodes "
                    "start with new engines); the file was left untouched.")
    assert log.read_bytes() == before and sorted(tmp_path.iterdir()) == beside


def test_integrity_problems_read_as_one_sentence(run_log, tmp_path):
    log = _only_late_tick_pages(copy_of(run_log, tmp_path / "damaged.sqlite"))  # found by the integrity check
    result = invoke("simulate", LIGHT, "--steps", "5", "--resume", log)
    assert "btreeInitPage() returns error code 11, and 4 or more other problems)" in result.stderr, result.stderr
    assert "*** in database main ***" not in result.stderr


def _full_disk(monkeypatch):
    """Every SQLite connection may not grow its file: SQLite then fails a write with SQLITE_FULL,
    "database or disk is full", exactly as when a write meets a full disk (os_unix.c turns a short
    write with ENOSPC into SQLITE_FULL). A test cannot fill a real disk (that needs a small file
    system mounted), so a page limit stands in for one; everything else is the real command on a
    real file: `PRAGMA max_page_count` set to the file's page count on each connection as it opens.
    """
    connect = sqlite3.connect

    def capped(*args, **kwargs):
        conn = connect(*args, **kwargs)
        pages = conn.execute("PRAGMA page_count").fetchone()[0]
        conn.execute(f"PRAGMA max_page_count = {max(pages, 1)}")  # 0 would leave it unlimited
        return conn

    monkeypatch.setattr(sqlite3, "connect", capped)


def _sessions(log):
    with sqlite3.connect(f"file:{log}?mode=ro", uri=True) as db:
        rows = db.execute("SELECT id FROM sessions").fetchall(), db.execute("PRAGMA integrity_check").fetchone()[0]
    db.close()
    return rows


@pytest.mark.parametrize("option", ["--resume", "--log"])
def test_a_full_disk_is_called_full_not_damaged(run_log, tmp_path, monkeypatch, option):
    log = copy_of(run_log, tmp_path / "run.sqlite")
    db = sqlite3.connect(log)
    db.execute("VACUUM")  # no free pages inside the file: the new session's row must grow it, as on a full disk
    db.close()
    before = _sessions(log)
    with monkeypatch.context() as patched:
        _full_disk(patched)
        result = invoke("simulate", LIGHT, "--steps", "5", option, log)
    assert result.exit_code == 1, result.output
    assert result.stderr.splitlines() == [
        f"error: {log}: the disk holding it is full (SQLite: database or disk is full)",
        "hint: Free space on that disk, then run the same command again (nothing recorded in the log so far is lost).",
    ]
    assert _sessions(log) == before and before[1] == "ok"  # nothing lost, nothing half written
    again = invoke("simulate", LIGHT, "--steps", "5", option, log)  # space freed: the same command works
    assert again.exit_code == 0, again.output
    assert len(_sessions(log)[0]) == len(before[0]) + 1


def test_a_full_disk_while_a_new_log_is_created(tmp_path, monkeypatch):
    log = tmp_path / "new.sqlite"
    with monkeypatch.context() as patched:
        _full_disk(patched)
        result = invoke("simulate", LIGHT, "--steps", "5", "--log", log)
    assert result.exit_code == 1 and "Traceback" not in result.output, result.output
    assert f"error: {log}: the disk holding it is full (SQLite: database or disk is full)" in result.stderr
    assert sorted(tmp_path.iterdir()) == []  # the half-built file beside it is removed too


def test_an_operating_system_full_disk_reads_the_same(tmp_path):
    """ENOSPC from the operating system (creating the file beside a new log) maps to the same words."""
    log = tmp_path / "new.sqlite"
    error = sqlite_failure(log, OSError(errno.ENOSPC, "No space left on device"), appending=True)
    assert error.message == f"{log}: the disk holding it is full (No space left on device)"
    assert error.hint.startswith("Free space on that disk, then run the same command again")
