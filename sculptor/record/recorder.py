"""The recorder: every tick, event and snapshot of a run into one SQLite file.

The tick loop only appends to a deque (a few hundred nanoseconds); a writer
thread turns records into rows and writes them in batches, committing at
least every ``commit_interval`` seconds so a ``kill -9`` loses at most that
much. The deque is bounded: when the disk falls behind, :meth:`Recorder.tick`
blocks until the writer has caught up, so the run slows down instead of
losing rows or growing memory (thesis appendix B.2 paused the threads for the
same reason).
"""

from __future__ import annotations

import json
import os
import sqlite3
import tempfile
import threading
import time as _time
from collections import deque
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from sculptor import __version__
from sculptor.record import schema
from sculptor.record.arrays import to_npy
from sculptor.record.check import corrupted, header_version, open_readonly
from sculptor.record.errors import LogFileError
from sculptor.record.graphinfo import node_clusters
from sculptor.record.rows import fields_of, tick_row
from sculptor.record.session import SessionInfo
from sculptor.record.snapshots import Snapshot, read_latest_snapshots

_INSERT_TICK = "INSERT INTO ticks VALUES (" + ",".join("?" * 17) + ")"
_CHUNK = 4096


class RecorderError(RuntimeError):
    """The writer thread failed (disk full, file removed ...); the run should stop."""


class Recorder:
    """Write one session of a run into a log file.

    Use :meth:`create` for a new session and :meth:`resume` to continue from
    the newest snapshots; both return an open recorder (also a context manager).

    Parameters
    ----------
    max_pending : int
        Records held in memory before :meth:`tick` blocks (the queue bound).
    commit_interval : float
        Wall seconds between commits at most (crash-loss bound).
    """

    def __init__(self, path: Path, conn: sqlite3.Connection, session: int, info: SessionInfo,
                 snapshots: dict[str, Snapshot], resumed_from: int | None,
                 max_pending: int, commit_interval: float) -> None:
        self.path = path
        self.session = session
        self.snapshots = snapshots
        self.resumed_from = resumed_from
        self.stalls = 0
        self._conn = conn
        self._clusters = dict(node_clusters(info.graph_json()))
        self._clusters.update(info.clusters)
        self._node_ids: dict[str, int] = dict(conn.execute("SELECT name, id FROM nodes"))
        self._ticks: deque[Any] = deque()
        self._other: deque[tuple] = deque()
        self._max = max_pending
        self._interval = commit_interval
        self._wake = threading.Event()
        self._drained = threading.Event()
        self._stop = False
        self._failure: BaseException | None = None
        self._flushes: list[threading.Event] = []
        self._closed = False
        self._thread = threading.Thread(target=self._run, name="sculptor-recorder", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------ opening
    @classmethod
    def create(cls, path: str | os.PathLike, info: SessionInfo, *, max_pending: int = 20000,
               commit_interval: float = 0.25) -> Recorder:
        """Start a new session, in a new file or appended to an existing log."""
        path = Path(path)
        if not path.exists():
            _new_file(path)
        conn = _open_for_writing(path)
        return cls._start(path, conn, info, {}, None, max_pending, commit_interval)

    @classmethod
    def resume(cls, path: str | os.PathLike, info: SessionInfo, *, max_pending: int = 20000,
               commit_interval: float = 0.25) -> Recorder:
        """Start a new session that continues from the newest snapshots in ``path``.

        The snapshots are in :attr:`snapshots` (node name -> :class:`Snapshot`)
        and the session they mostly came from in :attr:`resumed_from`.
        """
        path = Path(path)
        conn = _open_for_writing(path)
        try:
            snaps = read_latest_snapshots(conn)
        except sqlite3.DatabaseError as exc:
            conn.close()
            raise corrupted(path, exc) from None
        if not snaps:
            conn.close()
            raise LogFileError(path, "holds no engine snapshots to resume from",
                               "Resume from a log of a run that ran long enough to save state (or ended cleanly).")
        resumed = max(s.session for s in snaps.values())
        return cls._start(path, conn, info, snaps, resumed, max_pending, commit_interval)

    @classmethod
    def _start(cls, path, conn, info, snaps, resumed, max_pending, commit_interval) -> Recorder:
        cur = conn.execute(
            "INSERT INTO sessions (started, source, source_hash, graph, seed, scenario, links, profile,"
            " version, backend, resumed_from, extra) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)",
            (_time.time(), info.source, info.source_hash(), info.graph_json(), info.seed, info.scenario,
             info.links, info.profile, __version__, info.backend, resumed, json.dumps(info.extra)),
        )
        return cls(path, conn, cur.lastrowid, info, snaps, resumed, max_pending, commit_interval)

    # ------------------------------------------------------------ the tick loop's side
    def tick(self, record: Any) -> None:
        """Queue one node tick (a TickRecord or a mapping with its field names).

        The record is kept until written: do not mutate it afterwards.
        Blocks while the queue is full.
        """
        self._ticks.append(record)
        if len(self._ticks) >= self._max:
            self._wait_for_room()

    def event(self, time: Any, kind: str | None = None, source: str | None = None,
              data: Mapping[str, Any] | None = None) -> None:
        """Queue an event: ``event(t, kind, node_or_None, data)`` or ``event(Event)``."""
        if kind is None:  # an Event object from sculptor.runtime.backend
            time, kind, source, data = time.time, time.kind, time.source, time.detail
        self._other.append(("event", float(time), kind, source, json.dumps(dict(data or {}), default=str)))

    def snapshot(self, node: str, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray],
                 time: float) -> None:
        """Queue a node's engine state (replaces that node's previous snapshot in this session).

        The state is encoded now (JSON + ``.npy`` bytes), so the engine may go
        on changing its arrays.
        """
        encoded = [(name, to_npy(a)) for name, a in arrays.items()]
        self._other.append(("snapshot", node, float(time), json.dumps(dict(meta)), encoded))

    def flush(self, timeout: float | None = 30.0) -> None:
        """Block until everything queued so far is committed."""
        done = threading.Event()
        self._other.append(("flush", done))
        self._wake.set()
        if not done.wait(timeout):
            self._raise_failure()
            raise RecorderError(f"{self.path}: the recorder did not commit within {timeout} s")
        self._raise_failure()

    def close(self) -> None:
        """Write everything, mark the session ended and close the file."""
        if self._closed:
            return
        self._closed = True
        self._other.append(("end", _time.time()))
        self._stop = True
        self._wake.set()
        self._thread.join()
        self._conn.close()
        self._raise_failure()

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _wait_for_room(self) -> None:
        self.stalls += 1
        self._wake.set()
        while len(self._ticks) >= self._max:
            self._raise_failure()
            self._drained.wait(0.05)
            self._drained.clear()

    def _raise_failure(self) -> None:
        if self._failure is not None:
            raise RecorderError(f"{self.path}: recording failed: {self._failure}") from self._failure

    # ------------------------------------------------------------ the writer thread
    def _run(self) -> None:
        try:
            while True:
                self._wake.wait(self._interval)
                self._wake.clear()
                stop = self._stop
                self._write_pending()
                if stop and not self._ticks and not self._other:
                    return
        except BaseException as exc:  # reported to the tick loop by _raise_failure
            self._failure = exc
            for item in self._other:
                if item[0] == "flush":
                    item[1].set()
            self._drained.set()

    def _write_pending(self) -> None:
        conn = self._conn
        started = _time.monotonic()
        conn.execute("BEGIN")
        flushes = []
        while self._ticks or self._other:
            self._write_ticks()
            while self._other:
                item = self._other.popleft()
                if item[0] == "flush":
                    flushes.append(item[1])
                else:
                    getattr(self, "_write_" + item[0])(*item[1:])
            if _time.monotonic() - started >= self._interval:
                conn.execute("COMMIT")
                started = _time.monotonic()
                conn.execute("BEGIN")
        conn.execute("COMMIT")
        for done in flushes:
            done.set()

    def _write_ticks(self) -> None:
        """Write one chunk of the queued ticks (so commits are never starved)."""
        popleft, session = self._ticks.popleft, self.session
        rows = []
        for _ in range(min(_CHUNK, len(self._ticks))):
            f = fields_of(popleft())
            rows.append(tick_row(session, self._node_id(f["node"]), f))
        self._drained.set()
        self._conn.executemany(_INSERT_TICK, rows)

    def _write_event(self, time: float, kind: str, source: str | None, data: str) -> None:
        self._conn.execute("INSERT INTO events VALUES (?,?,?,?,?)", (self.session, time, kind, source, data))

    def _write_snapshot(self, node: str, time: float, meta: str, arrays: list[tuple[str, bytes]]) -> None:
        nid = self._node_id(node)
        self._conn.execute("INSERT OR REPLACE INTO snapshots VALUES (?,?,?,?)", (self.session, nid, time, meta))
        self._conn.execute("DELETE FROM snapshot_arrays WHERE session = ? AND node = ?", (self.session, nid))
        self._conn.executemany("INSERT INTO snapshot_arrays VALUES (?,?,?,?)",
                               [(self.session, nid, name, data) for name, data in arrays])

    def _write_end(self, ended: float) -> None:
        self._conn.execute("UPDATE sessions SET ended = ? WHERE id = ?", (ended, self.session))

    def _node_id(self, name: str) -> int:
        nid = self._node_ids.get(name)
        if nid is None:
            cluster = self._clusters.get(name, name.split(".", 1)[0])
            nid = self._conn.execute("INSERT INTO nodes (name, cluster) VALUES (?, ?)", (name, cluster)).lastrowid
            self._node_ids[name] = nid
        return nid


def _new_file(path: Path) -> None:
    """Create an empty log atomically: built beside ``path``, then linked into place."""
    if not path.parent.is_dir():
        raise LogFileError(path, "cannot be created: its folder does not exist", "Create the folder or choose another path.")
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".new", dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; a log is an ordinary file
    try:
        conn = sqlite3.connect(tmp, isolation_level=None)
        schema.create(conn)
        conn.execute("PRAGMA journal_mode = WAL")
        conn.close()
        os.link(tmp, path)
    except FileExistsError:
        pass  # someone created it meanwhile: it is checked like any existing file
    except OSError as exc:
        raise LogFileError(path, f"cannot be created ({exc.strerror})", "Choose a writable path.") from None
    finally:
        os.unlink(tmp)


def _open_for_writing(path: Path) -> sqlite3.Connection:
    """Check an existing log read-only, then open it for appending (migrating it forward)."""
    version = header_version(path)
    open_readonly(path, integrity=True).close()
    try:
        conn = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
        conn.execute("PRAGMA busy_timeout = 5000")
        conn.execute("PRAGMA journal_mode = WAL")
        conn.execute("PRAGMA synchronous = NORMAL")
        schema.migrate(conn, version)
    except sqlite3.DatabaseError as exc:
        raise corrupted(path, exc) from None
    except PermissionError:
        raise LogFileError(path, "cannot be written (permission denied)", "Check the file's permissions.") from None
    return conn
