"""The latest engine state per node (thesis appendix B "Info type")."""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass
from typing import Any

import numpy as np

from sculptor.record.arrays import from_npy
from sculptor.record.errors import LogFileError


@dataclass
class Snapshot:
    """One node's engine state as plain data, as handed to ``CBLAEngine.from_state``.

    Attributes
    ----------
    meta : dict
        The JSON part of the state.
    arrays : dict of str to ndarray
        The array part of the state.
    time : float
        Run time at which it was taken.
    session : int
        The session that wrote it.
    """

    meta: dict[str, Any]
    arrays: dict[str, np.ndarray]
    time: float
    session: int


def read_latest_snapshots(conn: sqlite3.Connection, session: int | None = None,
                          node: str | None = None) -> dict[str, Snapshot]:
    """Node name -> newest snapshot (of ``session``, or of the newest session that has one); only ``node``'s
    when given (a figure of one node need not load the arrays of sixty)."""
    where = " AND ".join(w for w, v in (("s.session = :session", session), ("n.name = :node", node)) if v is not None)
    rows = conn.execute(
        f"""SELECT n.name, s.session, s.node, s.time, s.meta FROM snapshots s
            JOIN nodes n ON n.id = s.node {"WHERE " + where if where else ""}
            ORDER BY s.session, s.time""",
        {"session": session, "node": node},
    ).fetchall()
    latest: dict[str, tuple] = {}
    for name, sess, nid, time, meta in rows:  # later rows overwrite earlier ones
        latest[name] = (sess, nid, time, meta)
    out = {}
    for name, (sess, nid, time, meta) in latest.items():
        arrays = {
            key: from_npy(data)
            for key, data in conn.execute(
                "SELECT name, data FROM snapshot_arrays WHERE session = ? AND node = ?", (sess, nid))
        }
        out[name] = Snapshot(json.loads(meta), arrays, time, sess)
    return out


def no_state(path: object) -> LogFileError:
    """The refusal of ``--resume`` for a log that holds no engine state at all, and what to do instead.

    Every run saves its new engines when it starts, so only a log whose runs had no
    CBLA node, were killed in their first moments, or were written by an older
    sculptor has none; nothing in it can be continued.
    """
    return LogFileError(
        path, "holds no engine state to resume from: no run in it saved a snapshot (a run saves its engines "
              "as it starts, every 120 s of run time and at its end; this one has no CBLA node, or was stopped "
              "before its first snapshot was committed, or was written by an older sculptor)",
        f"There is nothing to continue: drop --resume and run with --log {path} instead, which appends a new "
        f"session with new engines (or resume from another log).")
