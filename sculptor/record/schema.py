"""The log file's schema, its version and the forward migrations.

The version lives in ``PRAGMA user_version`` (and in the ``meta`` table) and
the file is marked as sculptor's with ``PRAGMA application_id``, so a file of
another program is recognised from its 100-byte header before SQLite touches
it. docs/data.md describes every table.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable

import numpy as np

from sculptor.contracts.ticks import FIELDS, VECTOR, table_columns

#: ``PRAGMA application_id``: the bytes "SCLP".
APPLICATION_ID = 0x53434C50
#: The schema this program writes; older files are migrated forward to it.
SCHEMA_VERSION = 3


def _ticks_table(version: int, vector_type: str) -> str:
    """``CREATE TABLE ticks`` as schema ``version`` lays it out, from the tick record's field list
    (vectors as ``vector_type``: TEXT, JSON arrays, in versions 1 and 2; BLOB, little-endian float64, from 3)."""
    return "\nCREATE TABLE ticks (\n    " + ",\n    ".join(table_columns(version, vector_type)) + "\n);\n"


_V1 = """
CREATE TABLE meta (
    key   TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE sessions (
    id           INTEGER PRIMARY KEY,
    started      REAL NOT NULL,      -- wall clock, seconds since the epoch
    ended        REAL,               -- NULL while running or after a crash
    source       TEXT,               -- the .sculpt source text
    source_hash  TEXT,               -- sha256 of the source text
    graph        TEXT,               -- compiled runtime graph, canonical JSON
    seed         INTEGER,
    scenario     TEXT,
    links        TEXT,
    profile      TEXT,
    version      TEXT NOT NULL,      -- sculptor version that wrote the session
    backend      TEXT,
    resumed_from INTEGER REFERENCES sessions(id),
    extra        TEXT NOT NULL DEFAULT '{}'   -- JSON object, anything else
);
CREATE TABLE nodes (
    id      INTEGER PRIMARY KEY,
    name    TEXT NOT NULL UNIQUE,
    cluster TEXT
);
""" + _ticks_table(1, "TEXT") + """
CREATE INDEX ticks_by_time ON ticks(session, time);
CREATE TABLE events (
    session INTEGER NOT NULL,
    time    REAL NOT NULL,
    kind    TEXT NOT NULL,
    source  TEXT,
    data    TEXT NOT NULL DEFAULT '{}'    -- JSON object
);
CREATE INDEX events_by_time ON events(session, time);
CREATE TABLE snapshots (
    session INTEGER NOT NULL,
    node    INTEGER NOT NULL REFERENCES nodes(id),
    time    REAL NOT NULL,
    meta    TEXT NOT NULL,                -- JSON object
    PRIMARY KEY (session, node)
);
CREATE TABLE snapshot_arrays (
    session INTEGER NOT NULL,
    node    INTEGER NOT NULL,
    name    TEXT NOT NULL,
    data    BLOB NOT NULL,                -- one .npy file, allow_pickle=False
    PRIMARY KEY (session, node, name)
);
"""

_V2_BLOCKS = """
CREATE TABLE tick_blocks (
    session INTEGER NOT NULL,
    t_min   REAL NOT NULL,
    t_max   REAL NOT NULL,
    n       INTEGER NOT NULL,
    nodes   BLOB NOT NULL,    -- n x int32 little-endian (nodes.id)
    times   BLOB NOT NULL,    -- n x float64 little-endian
    outputs BLOB NOT NULL     -- n x float64 little-endian, NaN for NULL
);
CREATE INDEX tick_blocks_by_time ON tick_blocks(session, t_min);
"""
_BACKFILL_ROWS = 4096


def block_row(session: int, nodes: np.ndarray, times: np.ndarray, outputs: np.ndarray) -> tuple:
    """One ``tick_blocks`` row: a columnar copy of some ticks' (node, time, output) for fast analysis."""
    return (session, float(times.min()), float(times.max()), len(times), nodes.astype("<i4").tobytes(),
            times.astype("<f8").tobytes(), outputs.astype("<f8").tobytes())


def read_block(nodes: bytes, times: bytes, outputs: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The arrays of one ``tick_blocks`` row."""
    return np.frombuffer(nodes, "<i4"), np.frombuffer(times, "<f8"), np.frombuffer(outputs, "<f8")


def _add_tick_blocks(conn: sqlite3.Connection) -> None:
    """1 -> 2: add ``tick_blocks`` and fill it from the ticks already there."""
    for statement in filter(str.strip, _V2_BLOCKS.split(";")):
        conn.execute(statement)  # not executescript: that would commit the migration's transaction
    cur = conn.execute("SELECT session, node, time, ifnull(output, 'nan') FROM ticks ORDER BY rowid")
    while rows := cur.fetchmany(_BACKFILL_ROWS):
        a = np.array(rows, dtype=float)
        for session in np.unique(a[:, 0]):
            part = a[a[:, 0] == session]
            conn.execute("INSERT INTO tick_blocks VALUES (?,?,?,?,?,?,?)",
                         block_row(int(session), part[:, 1], part[:, 2], part[:, 3]))


def _v3_ticks() -> str:
    """2 -> 3 as SQL: the ticks table rebuilt with BLOB vectors, every row copied (rowids kept)."""
    old = [f for f in FIELDS if f.since <= 2]
    names = [f.name for f in old]
    values = [f"sculptor_vector_blob({f.name})" if f.kind is VECTOR else f.name for f in old]
    return ("ALTER TABLE ticks RENAME TO ticks_v2;" + _ticks_table(3, "BLOB")
            + f"INSERT INTO ticks (rowid, session, {', '.join(names)})"
              f" SELECT rowid, session, {', '.join(values)} FROM ticks_v2 ORDER BY rowid;"
            + "DROP TABLE ticks_v2; CREATE INDEX ticks_by_time ON ticks(session, time);")


def _vector_blob(text: str | None) -> bytes | None:
    """A schema-2 vector (JSON array text) as a schema-3 blob."""
    return None if text is None else np.asarray(json.loads(text), dtype="<f8").ravel().tobytes()


def _vectors_as_blobs(conn: sqlite3.Connection) -> None:
    """2 -> 3: ``sensors`` and ``prediction`` become float64 blobs instead of JSON text (rowids kept)."""
    conn.create_function("sculptor_vector_blob", 1, _vector_blob, deterministic=True)
    for statement in filter(str.strip, _v3_ticks().split(";")):
        conn.execute(statement)


#: ``MIGRATIONS[v]`` turns a version-``v`` file into version ``v + 1``.
MIGRATIONS: dict[int, Callable[[sqlite3.Connection], None]] = {1: _add_tick_blocks, 2: _vectors_as_blobs}


def create(conn: sqlite3.Connection) -> None:
    """Lay out an empty file: version 1 in one transaction, then the migrations to the current version.

    Building every new file through the migrations keeps new and migrated
    files identical. ``conn`` must be in autocommit mode (``isolation_level=None``).
    """
    conn.executescript(
        f"PRAGMA application_id = {APPLICATION_ID};"
        "BEGIN;"
        + _V1
        + "INSERT INTO meta VALUES ('schema_version', '1');"
        "INSERT INTO meta VALUES ('program', 'sculptor');"
        "PRAGMA user_version = 1;"
        "COMMIT;"
    )
    migrate(conn, 1)


def migrate(conn: sqlite3.Connection, version: int) -> None:
    """Bring a file written at ``version`` forward to :data:`SCHEMA_VERSION`.

    ``conn`` must be in autocommit mode; each step is its own transaction.
    """
    while version < SCHEMA_VERSION:
        conn.execute("BEGIN")
        MIGRATIONS[version](conn)
        version += 1
        conn.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", (str(version),))
        conn.execute(f"PRAGMA user_version = {version}")
        conn.execute("COMMIT")
