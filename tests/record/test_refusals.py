"""Foreign, damaged and newer files are refused with a clear message and left byte-identical."""

from __future__ import annotations

import sqlite3

import pytest

from sculptor.record import LogReader, Recorder, SessionInfo, latest_snapshots
from sculptor.record.errors import LogFileError


def _log(path, make_tick, n=3000):
    with Recorder.create(path, SessionInfo(source="s")) as rec:
        for i in range(n):
            rec.tick(make_tick(i * 0.1, f"c{i % 4}.n{i % 15}", (i % 10) / 10))
    return path


def _all_openers(path):
    yield lambda: LogReader(path)
    yield lambda: Recorder.create(path, SessionInfo())
    yield lambda: Recorder.resume(path, SessionInfo())
    yield lambda: latest_snapshots(path)


def _listing(folder):
    return sorted(p.name for p in folder.iterdir())


def _refused(path, pattern):
    before, beside = path.read_bytes(), _listing(path.parent)
    for opener in _all_openers(path):
        with pytest.raises(LogFileError, match=pattern) as info:
            opener()
        assert str(path) in str(info.value) and info.value.hint
    assert path.read_bytes() == before
    assert _listing(path.parent) == beside  # no -wal or -shm files left beside it either


def test_another_programs_sqlite_file(tmp_path):
    path = tmp_path / "photos.db"
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE photos (id INTEGER PRIMARY KEY, name TEXT)")
    conn.execute("INSERT INTO photos (name) VALUES ('fin.jpg')")
    conn.commit()
    conn.close()
    _refused(path, "SQLite database of another program")


def test_a_file_that_is_not_sqlite(tmp_path):
    path = tmp_path / "notes.sqlite"
    path.write_text("c1.light0 was very bright today\n" * 20)
    _refused(path, "not a sculptor log")


def test_an_empty_file(tmp_path):
    path = tmp_path / "empty.sqlite"
    path.write_bytes(b"")
    _refused(path, "not a sculptor log")


def test_a_damaged_header(tmp_path, make_tick):
    path = _log(tmp_path / "run.sqlite", make_tick)
    data = bytearray(path.read_bytes())
    data[0:6] = b"XXXXXX"
    path.write_bytes(bytes(data))
    _refused(path, "header is damaged")


def test_corrupted_pages(tmp_path, make_tick):
    path = _log(tmp_path / "run.sqlite", make_tick)
    data = bytearray(path.read_bytes())
    page = 4096
    assert len(data) > 8 * page
    for p in range(2, len(data) // page - 1, 3):  # scribble over every third page's header
        data[p * page : p * page + 64] = bytes(range(64))
    path.write_bytes(bytes(data))
    _refused(path, "is damaged")


def test_corrupted_pages_of_a_file_in_wal_mode(tmp_path, make_tick):
    path = _log(tmp_path / "run.sqlite", make_tick)
    data = bytearray(path.read_bytes())
    data[18:20] = b"\x02\x02"  # the header says WAL mode (as a copy taken during a run would)
    for p in range(2, len(data) // 4096 - 1, 3):
        data[p * 4096 : p * 4096 + 64] = bytes(range(64))
    path.write_bytes(bytes(data))
    _refused(path, "is damaged")


def test_a_finished_log_is_read_without_side_files(tmp_path, make_tick):
    path = _log(tmp_path / "run.sqlite", make_tick)
    assert _listing(tmp_path) == ["run.sqlite"]  # the writer left WAL mode at the end
    before = path.read_bytes()
    with LogReader(path) as log:
        assert log.query("SELECT count(*) FROM ticks")[0][0] == 3000
    assert latest_snapshots(path) == {}
    assert _listing(tmp_path) == ["run.sqlite"] and path.read_bytes() == before


def test_a_truncated_file(tmp_path, make_tick):
    path = _log(tmp_path / "run.sqlite", make_tick)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    _refused(path, "is damaged")


def test_a_newer_schema(tmp_path, make_tick):
    path = _log(tmp_path / "run.sqlite", make_tick, n=10)
    conn = sqlite3.connect(path)
    conn.execute("PRAGMA user_version = 99")
    conn.close()
    _refused(path, "newer than this sculptor understands")


def test_a_missing_file_reads_clearly(tmp_path):
    with pytest.raises(LogFileError, match="no such log file"):
        LogReader(tmp_path / "nope.sqlite")


def test_an_unknown_session_names_the_choices(tmp_path, make_tick):
    path = _log(tmp_path / "run.sqlite", make_tick, n=10)
    with LogReader(path) as log, pytest.raises(LogFileError, match="Choose one of: 1"):
        log.session(4)
