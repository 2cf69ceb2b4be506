"""Older logs are read as they are, and migrated forward when a run appends to them.

Version 1 gets its ``tick_blocks`` backfilled; version 2's JSON-text vectors become float64 blobs
(version 3). The old files are built here as old sculptors built them: the version-1 layout, then the
version-1 -> 2 step, with vectors written as the schema-2 writer spelled them.
"""

from __future__ import annotations

import io
import math
import sqlite3
import struct

import pytest

from sculptor.analysis.activation import analyze
from sculptor.analysis.export import export_csv
from sculptor.record import LogReader, Recorder, SessionInfo
from sculptor.record import schema
from sculptor.record.errors import LogFileError


def _version_1_log(path, ticks=None):
    """A file as the first sculptor schema laid it out, with a hand-written session."""
    conn = sqlite3.connect(path, isolation_level=None)
    conn.executescript(f"PRAGMA application_id = {schema.APPLICATION_ID}; BEGIN;" + schema._V1
                       + "INSERT INTO meta VALUES ('schema_version', '1'); INSERT INTO meta VALUES ('program', 'sculptor');"
                       "PRAGMA user_version = 1; COMMIT;")
    conn.execute("INSERT INTO sessions (id, started, version) VALUES (1, 0, '0.1.0')")
    conn.executemany("INSERT INTO nodes VALUES (?, ?, ?)", [(1, "c1.a", "c1"), (2, "c2.a", "c2")])
    if ticks is None:
        ticks = [(1, k * 0.5, 1 + k % 2, "cbla", None, (k % 4) / 4, None, None, None, None, None, None, None, None,
                  None, None, None) for k in range(40)]
        ticks.append((1, 20.0, 1, "prescribed", None, None, None, None, None, None, None, None, None, None, None, None,
                      None))
    conn.executemany("INSERT INTO ticks VALUES (" + ",".join("?" * 17) + ")", ticks)
    conn.close()


#: Vectors as the schema-2 writer stored them (JSON text, json's spelling of non-finite values), and their values.
V2_VECTORS = [("[0.1, 0.25]", [0.1, 0.25]), ("[1.0, NaN, -Infinity]", [1.0, math.nan, -math.inf]),
              ("[]", []), ("[0.3333333333333333, 1e-300, 5.0]", [1 / 3, 1e-300, 5.0])]


def _version_2_log(path, n=40):
    """A schema-2 file: ``n`` CBLA ticks with vectors as JSON text and one prescribed tick without a prediction."""
    ticks = [(1, k * 0.5, 1 + k % 2, "cbla", V2_VECTORS[k % 4][0], (k % 4) / 4, V2_VECTORS[(k + 1) % 4][0], 0.01 * k,
              k % 3, 3, 0.5, 0.25, 0.3, k % 2, 1.2, 0.9, 0) for k in range(n)]
    ticks.append((1, n * 0.5, 2, "prescribed", "[0.5]", 0.75, None, None, None, None, None, None, None, None,
                  None, None, None))
    _version_1_log(path, ticks)
    conn = sqlite3.connect(path, isolation_level=None)
    conn.execute("BEGIN")
    schema.MIGRATIONS[1](conn)
    conn.execute("UPDATE meta SET value = '2' WHERE key = 'schema_version'")
    conn.execute("PRAGMA user_version = 2")
    conn.execute("COMMIT")
    conn.close()


def _export(path, session=None) -> str:
    out = io.StringIO()
    export_csv(path, out, session=session)
    return out.getvalue()


def _schema_of(path) -> list[tuple]:
    conn = sqlite3.connect(path)
    rows = conn.execute("SELECT type, name, tbl_name, sql FROM sqlite_master ORDER BY name").fetchall()
    conn.close()
    return rows


def _same_floats(a: list[float], b: list[float]) -> bool:
    return len(a) == len(b) and all(x == y or (math.isnan(x) and math.isnan(y)) for x, y in zip(a, b))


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
        assert log.version == 3
        assert log.query("SELECT value FROM meta WHERE key = 'schema_version'") == [("3",)]
        assert log.query("SELECT session, sum(n) FROM tick_blocks GROUP BY session") == [(1, 41), (2, 1)]
    new = analyze(path, session=1)
    assert (new.total, new.clusters) == (pytest.approx(old.total), pytest.approx(old.clusters))
    assert list(new.series["total"]) == pytest.approx(list(old.series["total"]))
    assert analyze(path, session=2).total == 1.0


def test_version_2_is_read_and_exported_without_change(tmp_path):
    path = tmp_path / "v2.sqlite"
    _version_2_log(path)
    before = path.read_bytes()
    with LogReader(path) as log:
        assert log.version == 2
    text = _export(path)
    assert path.read_bytes() == before  # reading never migrates
    lines = text.splitlines()
    assert len(lines) == 42
    assert lines[1].endswith(',"[0.1, 0.25]","[1.0, NaN, -Infinity]"')  # the stored JSON text as it is
    assert lines[-1].endswith(",[0.5],")


def test_version_2_vectors_become_blobs_and_export_prints_the_same(tmp_path):
    path = tmp_path / "v2.sqlite"
    _version_2_log(path)
    exported = _export(path)
    old = analyze(path, session=1)
    conn = sqlite3.connect(path)
    old_rows = conn.execute("SELECT rowid, session, time, node, engine, output, error, region, regions, action_value,"
                            " best_action, epsilon, explored, relative_action_value, m_max, idle FROM ticks").fetchall()
    conn.close()
    with Recorder.create(path, SessionInfo(seed=3)) as rec:
        rec.tick({"time": 0.0, "node": "c1.a", "engine": "cbla", "sensors": [0.5, float("nan")], "output": 1.0,
                  "prediction": [2.5]})
    with LogReader(path) as log:
        assert log.version == 3
        assert log.query("SELECT value FROM meta WHERE key = 'schema_version'") == [("3",)]
        assert log.query("PRAGMA integrity_check") == [("ok",)]
        # every other column and the rowids are as they were
        assert log.query("SELECT rowid, session, time, node, engine, output, error, region, regions, action_value,"
                         " best_action, epsilon, explored, relative_action_value, m_max, idle FROM ticks"
                         " WHERE session = 1") == old_rows
        vectors = log.query("SELECT sensors, prediction FROM ticks WHERE session = 1 ORDER BY rowid")
        assert log.query("SELECT sensors, prediction FROM ticks WHERE session = 2") == [
            (struct.pack("<2d", 0.5, math.nan), struct.pack("<d", 2.5))]
    for k, (sensors, prediction) in enumerate(vectors[:-1]):
        for blob, (_, values) in ((sensors, V2_VECTORS[k % 4]), (prediction, V2_VECTORS[(k + 1) % 4])):
            assert type(blob) is bytes and len(blob) == 8 * len(values)
            assert _same_floats(list(struct.unpack(f"<{len(values)}d", blob)), values)
    assert vectors[-1] == (struct.pack("<d", 0.5), None)  # the prescribed tick's prediction stays NULL
    assert _export(path, session=1) == exported
    assert _export(path, session=2).splitlines()[1].endswith(',"[0.5, NaN]",[2.5]')
    new = analyze(path, session=1)
    assert (new.total, new.clusters) == (pytest.approx(old.total), pytest.approx(old.clusters))


def test_a_migrated_file_has_the_layout_of_a_new_one(tmp_path):
    old, new = tmp_path / "v2.sqlite", tmp_path / "new.sqlite"
    _version_2_log(old, n=3)
    Recorder.create(old, SessionInfo()).close()
    Recorder.create(new, SessionInfo()).close()
    layout = _schema_of(new)
    assert _schema_of(old) == layout
    ticks_sql, = [sql for kind, name, _, sql in layout if name == "ticks"]
    assert "sensors               BLOB" in ticks_sql and "prediction            BLOB" in ticks_sql
    assert ("index", "ticks_by_time", "ticks") in [row[:3] for row in layout]


def test_a_corrupted_version_2_file_is_refused_and_not_migrated(tmp_path):
    path = tmp_path / "v2.sqlite"
    _version_2_log(path, n=3000)
    data = bytearray(path.read_bytes())
    assert len(data) > 8 * 4096
    for p in range(2, len(data) // 4096 - 1, 3):  # scribble over every third page's header
        data[p * 4096 : p * 4096 + 64] = bytes(range(64))
    path.write_bytes(bytes(data))
    for opener in (Recorder.create, Recorder.resume):
        with pytest.raises(LogFileError, match="is damaged"):
            opener(path, SessionInfo())
    assert path.read_bytes() == bytes(data)


def test_a_new_file_is_built_through_the_migrations(tmp_path):
    path = tmp_path / "new.sqlite"
    rec = Recorder.create(path, SessionInfo())
    rec.flush()
    with open(path, "rb") as fh:
        assert fh.read(20)[18:20] == b"\x02\x02"  # WAL while recording (crash safety) ...
    rec.close()
    conn = sqlite3.connect(path)
    assert conn.execute("PRAGMA user_version").fetchone() == (schema.SCHEMA_VERSION,)
    assert conn.execute("PRAGMA application_id").fetchone() == (schema.APPLICATION_ID,)
    assert conn.execute("PRAGMA journal_mode").fetchone() == ("delete",)  # ... a rollback journal once finished
    assert {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")} == {
        "meta", "sessions", "nodes", "ticks", "events", "snapshots", "snapshot_arrays", "tick_blocks"}
    conn.close()
