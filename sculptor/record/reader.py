"""Read a log back (read-only): sessions, nodes, snapshots, and SQL for the analysis."""

from __future__ import annotations

import json
import os
import sqlite3
from collections.abc import Iterator
from itertools import chain
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sculptor.record.check import header_version, open_readonly
from sculptor.record.errors import LogFileError, sqlite_failure
from sculptor.record.schema import read_block
from sculptor.record.snapshots import Snapshot, read_latest_snapshots


@dataclass
class Session:
    """One row of the ``sessions`` table."""

    id: int
    started: float
    ended: float | None
    source: str | None
    source_hash: str | None
    graph: str | None
    seed: int | None
    scenario: str | None
    links: str | None
    profile: str | None
    version: str
    backend: str | None
    resumed_from: int | None
    extra: dict[str, Any]


class LogReader:
    """A checked, read-only view of a log file; never modifies it.

    ``integrity``: run ``PRAGMA quick_check`` first, so a damaged file is refused
    whatever part of it a caller reads (``analyze``, ``plot`` and ``export`` all
    do). ``appending``: the caller reads it to add a session to it (``--resume``),
    which the hints of its errors say. Every SQLite failure, on opening or on any
    read, is a :class:`LogFileError` (:func:`~sculptor.record.errors.sqlite_failure`).
    """

    def __init__(self, path: str | os.PathLike, *, integrity: bool = True, appending: bool = False) -> None:
        self.path = Path(path)
        self.appending = appending
        self.version = header_version(self.path)
        self.conn = open_readonly(self.path, integrity=integrity, appending=appending)

    def _failure(self, exc: sqlite3.Error) -> LogFileError:
        return sqlite_failure(self.path, exc, appending=self.appending)

    def query(self, sql: str, params: Any = ()) -> list[tuple]:
        """Run one read query; an SQLite failure becomes a :class:`LogFileError`."""
        try:
            return self.conn.execute(sql, params).fetchall()
        except sqlite3.Error as exc:
            raise self._failure(exc) from None

    def rows(self, sql: str, params: Any = (), size: int = 10_000) -> Iterator[list[tuple]]:
        """Stream a read query in chunks of ``size`` rows; an SQLite failure becomes a :class:`LogFileError`."""
        try:
            cur = self.conn.execute(sql, params)
            while chunk := cur.fetchmany(size):
                yield chunk
        except sqlite3.Error as exc:
            raise self._failure(exc) from None

    def array(self, sql: str, params: Any, columns: int) -> np.ndarray:
        """A numeric query's result as an (n, columns) float array, without per-row lists.

        Every selected value must be a number (filter NULLs in the SQL).
        """
        try:
            flat = np.fromiter(chain.from_iterable(self.conn.execute(sql, params)), dtype=float)
        except sqlite3.Error as exc:
            raise self._failure(exc) from None
        return flat.reshape(-1, columns)

    def outputs(self, session: int, start: float, end: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Node ids, times and output levels of the ticks of ``session`` with start <= time < end.

        Read from the columnar ``tick_blocks`` (schema 2 on), or from ``ticks``
        in a version-1 file (read-only opening never migrates). Ticks without
        an output are left out.
        """
        if self.version < 2:
            a = self.array("SELECT node, time, output FROM ticks WHERE session = ? AND time >= ? AND time < ?"
                           " AND output IS NOT NULL", (session, start, end), 3)
            return a[:, 0].astype(np.int64), a[:, 1], a[:, 2]
        blocks = [read_block(*row) for row in self.query(
            "SELECT nodes, times, outputs FROM tick_blocks WHERE session = ? AND t_min < ? AND t_max >= ?",
            (session, end, start))]
        if not blocks:
            return np.zeros(0, np.int64), np.zeros(0), np.zeros(0)
        nodes, times, outputs = (np.concatenate(parts) for parts in zip(*blocks))
        keep = (times >= start) & (times < end) & ~np.isnan(outputs)
        return nodes[keep].astype(np.int64), times[keep], outputs[keep]

    def sessions(self) -> list[Session]:
        """Every session, oldest first."""
        rows = self.query("SELECT * FROM sessions ORDER BY id")
        return [Session(*row[:-1], json.loads(row[-1])) for row in rows]

    def session(self, number: int | None = None) -> Session:
        """Session ``number``, or the newest one when None."""
        sessions = self.sessions()
        if not sessions:
            raise LogFileError(self.path, "holds no sessions", "Record a run into it first.")
        if number is None:
            return sessions[-1]
        for s in sessions:
            if s.id == number:
                return s
        ids = ", ".join(str(s.id) for s in sessions)
        raise LogFileError(self.path, f"has no session {number}", f"Choose one of: {ids} (e.g. --session {sessions[-1].id}).")

    def nodes(self) -> dict[str, tuple[int, str | None]]:
        """Node name -> (id, cluster)."""
        return {name: (nid, cluster) for nid, name, cluster in self.query("SELECT id, name, cluster FROM nodes ORDER BY id")}

    def latest_snapshots(self, session: int | None = None, node: str | None = None) -> dict[str, Snapshot]:
        """Node name -> its newest snapshot (within ``session`` when given; only ``node``'s when given)."""
        try:
            return read_latest_snapshots(self.conn, session, node)
        except sqlite3.Error as exc:
            raise self._failure(exc) from None

    def close(self) -> None:
        """Release the file."""
        self.conn.close()

    def __enter__(self) -> LogReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def latest_snapshots(path: str | os.PathLike, session: int | None = None) -> dict[str, Snapshot]:
    """Node name -> newest engine snapshot in the log at ``path`` (for ``--resume``)."""
    with LogReader(path) as log:
        return log.latest_snapshots(session)
