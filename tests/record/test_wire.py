"""Tick batches travel from the recorder's encoder through the writer into SQLite with every field intact."""

from __future__ import annotations

import io
import json
import os
import sqlite3
import threading

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from sculptor.contracts.switching import ACTORS
from sculptor.contracts.ticks import ENGINE, FIELDS, FLAG, INT, NAME, REAL, TICK_FIELDS, VECTOR
from sculptor.record import encode, wire
from sculptor.record.recorder import _new_file, _open_for_writing
from sculptor.record.vectors import as_json, from_blob
from sculptor.record.writer import Writer

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
maybe = lambda s: st.none() | s  # noqa: E731
vector = maybe(st.lists(finite, max_size=5))

#: A value of each kind of tick field (the node's name from the two of the test log).
_BY_KIND = {REAL: maybe(finite), INT: maybe(st.integers(0, 1000)), FLAG: maybe(st.booleans()), VECTOR: vector,
            NAME: st.sampled_from(["a", "b.c"]), ENGINE: maybe(st.sampled_from([*ACTORS]))}
record = st.fixed_dictionaries({f.name: finite if f.kind is REAL and "NOT NULL" in f.constraint else _BY_KIND[f.kind]
                                for f in FIELDS})
COLUMNS = TICK_FIELDS
VECTORS = [f.name for f in FIELDS if f.kind is VECTOR]

#: The names frame of the test log: nodes 'a' (id 1) and 'b.c' (id 2), and the engine codes.
NAMES = wire.encode_json({"nodes": [[1, "a", None], [2, "b.c", None]],
                          "engines": [[1, "cbla"], [2, "prescribed"], [3, "reflex"], [4, None]]})


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    """A real log file with one session and nodes 'a' (id 1) and 'b.c' (id 2)."""
    path = tmp_path_factory.mktemp("wire") / "wire.sqlite"
    _new_file(path)
    conn = _open_for_writing(path)
    conn.execute("INSERT INTO sessions (started, version) VALUES (0, 'test')")
    writer = Writer(conn, 1)
    conn.execute("BEGIN")
    writer.apply(wire.NAMES, NAMES)
    conn.execute("COMMIT")
    yield conn, writer
    conn.close()


def _store(log, records):
    """Encode ``records`` as the recorder does, apply the frame as the writer does; the stored rows."""
    conn, writer = log
    cols = encode.batch_columns(records)
    node_ids = [{"a": 1, "b.c": 2}[n] for n in cols[1]]
    engine_ids = [{"cbla": 1, "prescribed": 2, "reflex": 3, None: 4}[e] for e in cols[2]]
    conn.execute("BEGIN")
    conn.execute("DELETE FROM ticks")
    conn.execute("DELETE FROM tick_blocks")
    writer.apply(wire.TICKS, encode.encode_ticks(cols, node_ids, engine_ids))
    conn.execute("COMMIT")
    rows = conn.execute(f"SELECT {', '.join(COLUMNS)} FROM ticks ORDER BY rowid").fetchall()
    return rows, conn.execute("SELECT n, nodes, times, outputs FROM tick_blocks").fetchall()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(record, min_size=1, max_size=20))
def test_every_field_round_trips_into_sqlite(log, records):
    rows, blocks = _store(log, records)
    assert len(rows) == len(records)
    for row, r in zip(rows, records):
        stored = dict(zip(COLUMNS, row))
        for name in VECTORS:
            blob = stored.pop(name)
            assert blob is None or type(blob) is bytes, name
            assert (None if blob is None else from_blob(blob)) == r[name], name
        expected = {k: (int(v) if isinstance(v, bool) else v) for k, v in r.items() if k not in VECTORS}
        expected["node"] = {"a": 1, "b.c": 2}[r["node"]]
        assert stored == expected
        for name in (f.name for f in FIELDS if f.kind in (INT, FLAG)):
            assert stored[name] is None or type(stored[name]) is int, name
    (n, nodes, times, outputs), = blocks
    assert n == len(records)
    assert np.frombuffer(nodes, "<i4").tolist() == [row[1] for row in rows]
    assert np.frombuffer(times, "<f8").tolist() == [r["time"] for r in records]
    assert [None if np.isnan(v) else v for v in np.frombuffer(outputs, "<f8").tolist()] == [r["output"] for r in records]


@pytest.mark.parametrize("variables", [32766, 999, 40, 17])
def test_a_batch_longer_than_one_insert_statement_is_stored_whole_and_in_order(log, variables):
    """The writer inserts up to 64 rows per statement, fewer where the SQLite build allows fewer variables."""
    conn, _ = log
    default = conn.setlimit(sqlite3.SQLITE_LIMIT_VARIABLE_NUMBER, variables)
    try:
        writer = Writer(conn, 1)
        writer.apply(wire.NAMES, NAMES)
        records = [{"time": 0.5 * k, "node": "a" if k % 3 else "b.c", "engine": "cbla",
                    "sensors": [k / 1000.0] * (k % 4), "output": k / 150.0, "region": k} for k in range(150)]
        rows, _ = _store((conn, writer), records)
    finally:
        conn.setlimit(sqlite3.SQLITE_LIMIT_VARIABLE_NUMBER, default)
    stored = [dict(zip(COLUMNS, row)) for row in rows]
    assert [(s["time"], s["region"], s["output"]) for s in stored] == [(0.5 * k, k, k / 150.0) for k in range(150)]
    assert [s["node"] for s in stored] == [1 if k % 3 else 2 for k in range(150)]
    assert [from_blob(s["sensors"]) for s in stored] == [r["sensors"] for r in records]


def test_numpy_values_vector_outputs_and_non_finite_sensors(log):
    records = [{"time": np.float64(1.5), "node": "a", "engine": "cbla", "sensors": np.array([[0.25, 0.5]]),
                "output": np.array([0.2, 0.4]), "prediction": np.array([0.1]), "region": np.int64(3)},
               {"time": 2.0, "node": "a", "engine": "cbla", "sensors": [1.0, float("nan"), float("-inf")], "output": 0.5}]
    rows, _ = _store(log, records)
    stored = [dict(zip(COLUMNS, row)) for row in rows]
    assert [s["output"] for s in stored] == pytest.approx([0.3, 0.5])
    assert [s["region"] for s in stored] == [3, None]
    assert [s["sensors"] for s in stored] == [np.array([0.25, 0.5], "<f8").tobytes(),
                                              np.array([1.0, np.nan, -np.inf], "<f8").tobytes()]
    assert [s["prediction"] for s in stored] == [np.array([0.1], "<f8").tobytes(), None]
    # what export prints, character for character what schema 2 stored as text
    assert [as_json(s["sensors"]) for s in stored] == ["[0.25, 0.5]", "[1.0, NaN, -Infinity]"]


def test_snapshot_frames_keep_their_arrays():
    arrays = {"x": np.arange(3.0), "ids": np.array([4, 5], dtype=np.int32), "empty": np.zeros((0, 2))}
    node, t, meta, blobs = wire.decode_snapshot(encode.encode_snapshot("c1.n", 2.5, {"k": np.int64(7)}, arrays))
    assert (node, t, json.loads(meta)) == ("c1.n", 2.5, {"k": 7})
    assert [name for name, _ in blobs] == ["x", "ids", "empty"]
    for name, data in blobs:
        loaded = np.load(io.BytesIO(data), allow_pickle=False)
        assert loaded.dtype == arrays[name].dtype and np.array_equal(loaded, arrays[name])


def _sent_through_a_pipe(parts):
    """The bytes a reader gets from a real pipe when one frame of ``parts`` is written to it."""
    read_end, write_end = os.pipe()
    chunks: list[bytes] = []
    reader = threading.Thread(target=lambda: chunks.extend(iter(lambda: os.read(read_end, 65536), b"")))
    reader.start()
    wire.write_frame(write_end, wire.TICKS, parts)
    os.close(write_end)
    reader.join()
    os.close(read_end)
    return b"".join(chunks)


def test_a_frame_of_more_pieces_than_one_writev_takes_arrives_whole():
    parts = [bytes([k % 251]) * (k % 7) for k in range(3 * wire._IOV_MAX + 5)]
    got = _sent_through_a_pipe(parts)
    kind, payload = wire.read_frame(io.BytesIO(got))
    assert (kind, payload) == (wire.TICKS, b"".join(parts))


def test_a_write_cut_short_goes_on_from_the_first_byte_not_written(monkeypatch):
    # a signal can end writev part of the way; this gather never writes more than 1,000 bytes at a time
    calls = []

    def short_writev(fd, buffers):
        calls.append(len(buffers))
        return os.write(fd, b"".join(buffers)[:1000])

    monkeypatch.setattr(wire, "_gather", short_writev)
    parts = [os.urandom(n) for n in (3, 1500, 0, 999, 1, 4000)]
    got = _sent_through_a_pipe(parts)
    assert got == wire._HEAD.pack(wire.TICKS, sum(map(len, parts))) + b"".join(parts)
    assert len(calls) == 7  # 6,508 bytes, 1,000 at a time
