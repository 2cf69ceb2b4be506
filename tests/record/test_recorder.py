"""The recorder writes what it is given, and reads back the newest state."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import struct
import threading
import time

import numpy as np
import pytest

from sculptor.contracts.ticks import TickRecord
from sculptor.record import LogReader, Recorder, RecorderError, SessionInfo, latest_snapshots
from sculptor.record.errors import LogFileError


def _blob(*values: float) -> bytes:
    """A vector as schema 3 stores it, built independently of the code under test."""
    return struct.pack(f"<{len(values)}d", *values)


def test_ticks_events_and_session_round_trip(tmp_path, make_tick):
    path = tmp_path / "run.sqlite"
    graph = {"nodes": [{"name": "a.light0", "cluster": "north"}, {"name": "b.fin0"}]}
    info = SessionInfo(source="sculpture x {}", graph=graph, seed=11, scenario="quiet", links="spatial", backend="sim")
    with Recorder.create(path, info) as rec:
        rec.tick(make_tick(0.0, "a.light0", 0.25))
        rec.tick(TickRecord(1.0, "b.fin0", "prescribed", np.array([0.5, 0.7]), np.float64(0.75)))
        rec.event(0.5, "trigger", None, {"at": [1, 2]})
        session = rec.session
    with LogReader(path) as log:
        s = log.session()
        assert (s.id, s.seed, s.scenario, s.links, s.backend) == (session, 11, "quiet", "spatial", "sim")
        assert s.ended is not None and s.ended >= s.started
        assert json.loads(s.graph) == graph and len(s.source_hash) == 64
        assert log.nodes() == {"a.light0": (1, "north"), "b.fin0": (2, "b")}
        rows = log.query("SELECT time, node, engine, sensors, output, prediction, region, explored FROM ticks ORDER BY time")
        assert rows == [(0.0, 1, "cbla", _blob(0.1, 0.2), 0.25, _blob(0.1, 0.25), 0, 0),
                        (1.0, 2, "prescribed", _blob(0.5, 0.7), 0.75, None, None, None)]
        assert log.query("SELECT time, kind, source, data FROM events") == [(0.5, "trigger", None, '{"at": [1, 2]}')]


def test_second_create_appends_a_session(tmp_path, make_tick):
    path = tmp_path / "run.sqlite"
    for n in range(2):
        with Recorder.create(path, SessionInfo(seed=n)) as rec:
            rec.tick(make_tick(0.0, "c1.n", 0.1 * n))
    with LogReader(path) as log:
        assert [s.seed for s in log.sessions()] == [0, 1]
        assert log.query("SELECT session, output FROM ticks ORDER BY session") == [(1, 0.0), (2, 0.1)]


def test_the_writer_is_this_sculptor_whatever_the_working_directory(tmp_path, monkeypatch, make_tick):
    """``python -m`` puts the working directory first on the module path: a ``sculptor`` package there
    (a user's folder of that name, another checkout) must not become the writer process's."""
    decoy = tmp_path / "sculptor"
    decoy.mkdir()
    (decoy / "__init__.py").write_text("raise ImportError('the writer imported the sculptor of its working directory')\n")
    monkeypatch.chdir(tmp_path)
    with Recorder.create("run.sqlite", SessionInfo()) as rec:  # relative to the user's directory, as typed
        rec.tick(make_tick(0.0, "c1.n", 0.5))
    with LogReader(tmp_path / "run.sqlite") as log:
        assert log.query("SELECT node, output FROM ticks") == [(1, 0.5)]


def test_snapshot_keeps_latest_and_resume_returns_it(tmp_path):
    path = tmp_path / "run.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        rec.snapshot("c1.n", {"step": 1}, {"x": np.zeros(3)}, time=1.0)
        rec.snapshot("c1.n", {"step": 2}, {"x": np.arange(3.0), "ids": np.array([4, 5])}, time=2.0)
        rec.snapshot("c2.n", {"step": 9}, {}, time=1.5)
        first = rec.session
    snaps = latest_snapshots(path)
    assert snaps["c1.n"].meta == {"step": 2} and snaps["c1.n"].time == 2.0
    np.testing.assert_array_equal(snaps["c1.n"].arrays["x"], [0.0, 1.0, 2.0])
    assert snaps["c1.n"].arrays["ids"].dtype.kind == "i"
    with LogReader(path) as log:
        assert log.query("SELECT count(*) FROM snapshots") == [(2,)]
    with Recorder.resume(path, SessionInfo()) as rec:
        assert rec.resumed_from == first and rec.session == first + 1
        assert rec.snapshots["c2.n"].meta == {"step": 9}
        rec.snapshot("c1.n", {"step": 3}, {"x": np.ones(1)}, time=3.0)
    assert latest_snapshots(path)["c1.n"].meta == {"step": 3}
    assert latest_snapshots(path)["c2.n"].session == first  # not re-saved: the older state is still the newest
    assert latest_snapshots(path, session=first)["c1.n"].meta == {"step": 2}
    with LogReader(path) as log:
        assert log.session().resumed_from == first


def test_resume_without_snapshots_is_refused(tmp_path, make_tick):
    path = tmp_path / "run.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        rec.tick(make_tick(0.0, "c1.n", 0.5))
    with pytest.raises(LogFileError, match="holds no engine state to resume from"):
        Recorder.resume(path, SessionInfo())


def test_a_stalled_writer_blocks_the_tick_loop_and_loses_nothing(tmp_path, send_ticks):
    path = tmp_path / "run.sqlite"
    rec = Recorder.create(path, SessionInfo())
    os.kill(rec._proc.pid, signal.SIGSTOP)  # the disk "falls behind" completely
    submitted = []

    def loop():
        for i in range(0, 60_000, 600):
            send_ticks(rec, 600, start=i)
            submitted.append(i)

    worker = threading.Thread(target=loop)
    try:
        worker.start()
        stuck, deadline = -1, time.monotonic() + 20
        while len(submitted) != stuck and time.monotonic() < deadline:  # until the loop stops, however slow
            stuck = len(submitted)
            time.sleep(0.5)
        assert len(submitted) == stuck < 100, "the tick loop should wait, not run ahead of the writer"
    finally:
        os.kill(rec._proc.pid, signal.SIGCONT)
    worker.join()
    rec.close()
    assert rec.stalls > 0
    with LogReader(path) as log:
        assert log.query("SELECT count(*), count(DISTINCT time || ' ' || node) FROM ticks") == [(60_000, 60_000)]


def test_flush_commits_for_other_readers(tmp_path, make_tick):
    path = tmp_path / "run.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        rec.tick(make_tick(0.0, "c1.n", 0.5))
        rec.flush()
        other = sqlite3.connect(path)
        assert other.execute("SELECT count(*) FROM ticks").fetchone() == (1,)
        other.close()


def test_writer_failure_reaches_the_tick_loop(tmp_path, make_tick):
    rec = Recorder.create(tmp_path / "run.sqlite", SessionInfo())
    rec._proc.kill()
    rec._proc.wait()
    with pytest.raises(RecorderError, match="recording failed"):
        for i in range(10_000):
            rec.tick(make_tick(i * 0.01, "c1.n", 0.5))
        rec.flush()


def test_a_writer_that_could_not_start_says_why(tmp_path, monkeypatch, make_tick):
    """A writer that dies before it can report (here its Python finds a broken sqlite3 first) has its last word shown."""
    shadow = tmp_path / "shadow"
    shadow.mkdir()
    (shadow / "sqlite3.py").write_text("raise ImportError('this Python has no working sqlite3')\n")
    monkeypatch.setenv("PYTHONPATH", str(shadow))  # read by the writer process only: this one has its sqlite3
    rec = Recorder.create(tmp_path / "run.sqlite", SessionInfo())
    with pytest.raises(RecorderError, match=r"exit status 1\): ImportError: this Python has no working sqlite3"):
        rec.tick(make_tick(0.0, "c1.n", 0.5))
        rec.close()


def test_a_record_without_time_is_refused(tmp_path):
    with Recorder.create(tmp_path / "run.sqlite", SessionInfo()) as rec:
        with pytest.raises(ValueError, match="no time"):
            rec.tick({"node": "c1.n", "output": 0.5})
            rec.flush()


def test_a_record_without_node_is_refused(tmp_path):
    with Recorder.create(tmp_path / "run.sqlite", SessionInfo()) as rec:
        with pytest.raises(TypeError, match="'node' must be a string"):
            rec.tick({"time": 0.0, "output": 0.5})
            rec.flush()


def test_a_partly_filled_batch_reaches_the_file_while_the_loop_is_idle(tmp_path, send_ticks):
    """The timer thread sends what waits, and the writer commits it, without another tick, flush or close."""
    path = tmp_path / "run.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        send_ticks(rec, 12)
        deadline = time.monotonic() + 30  # generous: only "eventually, without help" is asserted
        count = 0
        while count < 12 and time.monotonic() < deadline:
            time.sleep(0.05)
            other = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
            (count,), = other.execute("SELECT count(*) FROM ticks").fetchall()
            other.close()
        assert count == 12
