"""A version-1 log is read as it is, and migrated forward (blocks backfilled) when a run appends to it."""

from __future__ import annotations

import sqlite3

import pytest

from sculptor.analysis.activation import analyze
from sculptor.record import LogReader, Recorder, SessionInfo
from sculptor.record import schema


def _version_1_log(path):
    """A file as the first sculptor schema laid it out, with a hand-written session."""
    conn = sqlite3.connect(path, isolation_level=None)
    conn.executescript(f"PRAGMA application_id = {schema.APPLICATION_ID}; BEGIN;" + schema._V1
                       + "INSERT INTO meta VALUES ('schema_version', '1'); INSERT INTO meta VALUES ('program', 'sculptor');"
                       "PRAGMA user_version = 1; COMMIT;")
    conn.execute("INSERT INTO sessions (id, started, version) VALUES (1, 0, '0.1.0')")
    conn.executemany("INSERT INTO nodes VALUES (?, ?, ?)", [(1, "c1.a", "c1"), (2, "c2.a", "c2")])
    ticks = [(1, k * 0.5, 1 + k % 2, "cbla", None, (k % 4) / 4, None, None, None, None, None, None, None, None,
              None, None, None) for k in range(40)]
    ticks.append((1, 20.0, 1, "prescribed", None, None, None, None, None, None, None, None, None, None, None, None, None))
    conn.executemany("INSERT INTO ticks VALUES (" + ",".join("?" * 17) + ")", ticks)
    conn.close()


def test_version_1_is_read_without_change_then_migrated_by_a_writer(tmp_path):
    path = tmp_path / "old.sqlite"
    _version_1_log(path)
    before = path.read_bytes()
    old = analyze(path, session=1)
    with LogReader(path) as log:
        assert log.version == 1
    assert path.read_bytes() == before  # reading never migrates
    with Recorder.create(path, SessionInfo(seed=3)) as rec:
        rec.tick({"time": 0.0, "node": "c1.a", "engine": "cbla", "output": 1.0})
    with LogReader(path) as log:
        assert log.version == 2
        assert log.query("SELECT value FROM meta WHERE key = 'schema_version'") == [("2",)]
        assert log.query("SELECT session, sum(n) FROM tick_blocks GROUP BY session") == [(1, 41), (2, 1)]
    new = analyze(path, session=1)
    assert (new.total, new.clusters) == (pytest.approx(old.total), pytest.approx(old.clusters))
    assert list(new.series["total"]) == pytest.approx(list(old.series["total"]))
    assert analyze(path, session=2).total == 1.0


def test_a_new_file_is_built_through_the_migrations(tmp_path):
    path = tmp_path / "new.sqlite"
    Recorder.create(path, SessionInfo()).close()
    conn = sqlite3.connect(path)
    assert conn.execute("PRAGMA user_version").fetchone() == (schema.SCHEMA_VERSION,)
    assert conn.execute("PRAGMA application_id").fetchone() == (schema.APPLICATION_ID,)
    assert conn.execute("PRAGMA journal_mode").fetchone() == ("wal",)
    assert {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")} == {
        "meta", "sessions", "nodes", "ticks", "events", "snapshots", "snapshot_arrays", "tick_blocks"}
    conn.close()
