"""The recorder: every tick, event and snapshot of a run into one SQLite file.

The tick loop only appends the runtime's tick block (already packed bytes)
or a record to a batch (no clock, no conversion); every ``batch_size`` rows
the blocks' bytes, gathered by one ``writev`` rather than joined, or the records
packed in a few C-level calls, go as one frame (:mod:`sculptor.record.encode`; a
timer thread sends a batch that waited ``batch_age`` seconds) down a pipe to a writer process
(:mod:`sculptor.record.writer`), which builds the rows and commits at least
every ``commit_interval`` seconds, so a ``kill -9`` loses well under a second. The pipe and the writer's queue are
bounded: when the disk falls behind, :meth:`Recorder.ticks` (and ``tick``) blocks until the
writer has caught up, so the run slows down instead of losing rows or growing
memory (thesis appendix B.2 paused the threads for the same reason).
"""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time as _time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sculptor import __version__
from sculptor.contracts.blocks import BlockLayout, TickBlock
from sculptor.contracts.ticks import ENGINE_CODES
from sculptor.record import encode, schema, wire
from sculptor.record.check import header_version, open_readonly
from sculptor.record.errors import RUN_HINTS, LogFileError, failure_kind, sqlite_failure
from sculptor.record.graphinfo import node_clusters
from sculptor.record.session import SessionInfo
from sculptor.record.snapshots import Snapshot, no_state, read_latest_snapshots
from sculptor.record.writer import FAILURE

#: Rows per batch of tick blocks: packed bytes, nothing for the garbage collector, so batches are as
#: large as keeps one frame well inside the pipe (512 rows ~ 90 KB; at 128 the pipe writes cost a
#: test-bed run ~0.06 s, at 512 ~0.015 s, at 2048 frames outgrow the pipe and wait).
BATCH_SIZE = 512
#: Records per batch of :meth:`Recorder.tick` at most: a batch's records, with their two vector lists,
#: stay below the garbage collector's 700 net allocations, so holding them does not trigger a
#: collection every few hundred ticks (at 512 a test-bed run paid ~230 young and 1-2 full collections).
RECORD_BATCH = 128
#: Pipe capacity asked for: with the writer's 8-frame queue it absorbs the writer's pauses (a commit, a busy
#: core) without stalling the run, and bounds what is in flight (lost by kill -9 of the whole group) to ~10,000 rows.
_PIPE_BYTES = 1 << 20
#: The writer process starts here: ``python -m`` puts its working directory first on the module path, so
#: it imports this same sculptor, never a ``sculptor`` folder or another checkout in the user's directory.
_PACKAGE_ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Pacing:
    """How a recorder batches, and how its writer commits and checkpoints (see :class:`Recorder`)."""

    batch_size: int = BATCH_SIZE
    batch_age: float = 0.1
    commit_interval: float = 0.25
    wal_restart: float = 5.0


_PACED = Pacing()  # the defaults of create() and resume()


class RecorderError(RuntimeError):
    """The writer process failed (disk full, file removed ...); the run should stop."""


class Recorder:
    """Write one session of a run into a log file.

    Use :meth:`create` for a new session and :meth:`resume` to continue from
    the newest snapshots; both return an open recorder (also a context manager).

    Parameters of :meth:`create` and :meth:`resume` (kept as a :class:`Pacing`)
    ----------
    batch_size : int
        Rows collected before a batch is sent to the writer (records: at most :data:`RECORD_BATCH`).
    batch_age : float
        A partly filled batch is sent within twice this many seconds (by a timer thread).
    commit_interval : float
        Wall seconds between the writer's commits at most (crash-loss bound).
    wal_restart : float
        Wall seconds between the writer's full checkpoints, after which the WAL starts afresh
        (bounds the ``-wal`` file to about this long's rows).
    """

    def __init__(self, path: Path, session: int, info: SessionInfo, snapshots: dict[str, Snapshot],
                 resumed_from: int | None, node_ids: dict[str, int], pacing: Pacing) -> None:
        self.path = path
        self.session = session
        self.snapshots = snapshots
        self.resumed_from = resumed_from
        self.stalls = 0
        self._clusters = dict(node_clusters(info.graph_json()))
        self._clusters.update(info.clusters)
        self._node_ids = node_ids
        self._engine_ids: dict[str | None, int] = dict(ENGINE_CODES)  # the codes in the runtime's packed rows
        self._layouts: dict[BlockLayout, tuple[bytes, bytes]] = {}  # a block layout -> its nodes' ids and sensor counts
        self._batch: list[Any] = []  # records, or tick blocks when _blocks (never both)
        self._blocks = False
        self._rows = 0  # rows in the batch of blocks
        self._sent = 0  # batches sent so far: the timer sends only when this has not moved
        self._size = pacing.batch_size
        self._record_size = min(pacing.batch_size, RECORD_BATCH)
        self._age = pacing.batch_age
        self._lock = threading.Lock()
        self._closed = False
        self._flushes = 0
        self._reason: str | None = None  # why the writer stopped, once read from its stderr
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "sculptor.record.writer", str(path.absolute()), str(session),
             repr(pacing.commit_interval), repr(pacing.wal_restart)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=_PACKAGE_ROOT)
        _widen(self._proc.stdin)
        self._send(wire.NAMES, wire.encode_json({"nodes": [], "engines": [[i, e] for e, i in ENGINE_CODES.items()]}))
        self._timer = threading.Thread(target=self._send_stale, name="sculptor-recorder", daemon=True)
        self._timer.start()

    # ------------------------------------------------------------ opening
    @classmethod
    def create(cls, path: str | os.PathLike, info: SessionInfo, *, batch_size: int = _PACED.batch_size,
               batch_age: float = _PACED.batch_age, commit_interval: float = _PACED.commit_interval,
               wal_restart: float = _PACED.wal_restart) -> Recorder:
        """Start a new session, in a new file or appended to an existing log."""
        path = Path(path)
        if not path.exists():
            _new_file(path)
        conn = _open_for_writing(path)
        return cls._start(path, conn, info, {}, None, Pacing(batch_size, batch_age, commit_interval, wal_restart))

    @classmethod
    def resume(cls, path: str | os.PathLike, info: SessionInfo, *, batch_size: int = _PACED.batch_size,
               batch_age: float = _PACED.batch_age, commit_interval: float = _PACED.commit_interval,
               wal_restart: float = _PACED.wal_restart) -> Recorder:
        """Start a new session that continues from the newest snapshots in ``path``.

        The snapshots are in :attr:`snapshots` (node name -> :class:`Snapshot`)
        and the newest session they came from in :attr:`resumed_from`.
        """
        path = Path(path)
        conn = _open_for_writing(path)
        try:
            snaps = read_latest_snapshots(conn)
        except sqlite3.Error as exc:
            conn.close()
            raise sqlite_failure(path, exc, appending=True) from None
        if not snaps:
            conn.close()
            raise no_state(path)
        resumed = max(s.session for s in snaps.values())
        return cls._start(path, conn, info, snaps, resumed,
                          Pacing(batch_size, batch_age, commit_interval, wal_restart))

    @classmethod
    def _start(cls, path, conn, info, snaps, resumed, pacing: Pacing) -> Recorder:
        try:
            cur = conn.execute(
                "INSERT INTO sessions (started, source, source_hash, graph, seed, scenario, links, profile,"
                " version, backend, resumed_from, extra) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)",
                (_time.time(), info.source, info.source_hash(), info.graph_json(), info.seed, info.scenario,
                 info.links, info.profile, __version__, info.backend, resumed, json.dumps(info.extra)),
            )
            nodes = dict(conn.execute("SELECT name, id FROM nodes"))
        except sqlite3.Error as exc:  # a full disk is met here: the session row is the first write
            raise sqlite_failure(path, exc, appending=True) from None
        finally:
            conn.close()
        return cls(path, cur.lastrowid, info, snaps, resumed, nodes, pacing)

    # ------------------------------------------------------------ the tick loop's side
    def ticks(self, block: TickBlock) -> None:
        """Queue one rate-group tick (a :class:`~sculptor.contracts.blocks.TickBlock`, kept as it is).

        Blocks while the writer is behind.
        """
        with self._lock:
            if not self._blocks:
                if self._batch:
                    self._send_batch()  # records queued by tick() go first
                self._blocks = True
            self._batch.append(block)
            self._rows += len(block.layout.nodes)
            if self._rows >= self._size:
                self._send_batch()

    def tick(self, record: Any) -> None:
        """Queue one node tick (a TickRecord or a mapping with its field names).

        Blocks while the writer is behind.
        """
        with self._lock:
            if self._blocks:
                self._send_batch()
            batch = self._batch
            batch.append(record)
            if len(batch) >= self._record_size:
                self._send_batch()

    def event(self, time: Any, kind: str | None = None, source: str | None = None,
              data: Mapping[str, Any] | None = None) -> None:
        """Record an event: ``event(t, kind, node_or_None, data)`` or ``event(Event)``."""
        if kind is None:  # an Event object (sculptor.contracts.events)
            time, kind, source, data = time.time, time.kind, time.source, time.detail
        with self._lock:
            self._send_batch()
            self._send(wire.EVENT, wire.encode_json([float(time), kind, source, dict(data or {})]))

    def snapshot_round(self, time: float,
                       states: Iterable[tuple[str, Mapping[str, Any], Mapping[str, np.ndarray]]]) -> int:
        """Record one snapshot round: ``(node, meta, arrays)`` for each node, all taken at run ``time``.

        The round is stored all or nothing: the writer keeps it in one transaction of
        its own and commits it only once its last state has arrived, so a round cut
        short (the disk fills, the run is killed) leaves every node's previous snapshot
        in place (docs/data.md). Each state replaces that node's previous snapshot in
        this session, and is encoded as it comes (JSON + ``.npy`` bytes), so ``states``
        may be a generator calling ``get_state()`` and the engines may change afterwards.
        Returns the number of states recorded.
        """
        t = float(time)
        count = 0
        with self._lock:  # nothing else goes down the pipe until the round is complete
            self._send_batch()
            self._send(wire.ROUND, wire.encode_json({"time": t}))
            for node, meta, arrays in states:
                self._send(wire.SNAPSHOT, encode.encode_snapshot(node, t, dict(meta), arrays))
                count += 1
            self._send(wire.ROUND_END, wire.encode_json({"time": t, "nodes": count}))
        return count

    def snapshot(self, node: str, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray],
                 time: float) -> None:
        """Record a node's engine state (replaces that node's previous snapshot in this session):
        a round of one node (:meth:`snapshot_round`)."""
        self.snapshot_round(time, [(node, meta, arrays)])

    def flush(self) -> None:
        """Block until everything recorded so far is committed."""
        with self._lock:
            self._send_batch()
            self._flushes += 1
            token = f"flush {self._flushes}"
            self._send(wire.FLUSH, token.encode())
            if self._proc.stdout.readline().decode().strip() != token:
                raise self._failure()

    def close(self) -> None:
        """Write everything, mark the session ended and close the file."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            try:
                self._send_batch()
                self._send(wire.END, wire.encode_json({"ended": _time.time()}))
                self._proc.stdin.close()
            except RecorderError:
                pass  # reported below from the writer's exit status
            self._proc.wait()
            if self._proc.returncode != 0:
                raise self._failure()
            self._proc.stdout.close()
            self._proc.stderr.close()

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------ sending (lock held)
    def _send_batch(self) -> None:
        batch = self._batch
        if not batch:
            return
        self._batch = []
        self._sent += 1
        new_nodes: list[str] = []
        new_engines: list[str] = []
        if self._blocks:
            self._blocks, self._rows = False, 0
            layouts = self._layouts
            for layout in {b.layout: None for b in batch if b.layout not in layouts}:
                ids = _ids(layout.nodes, self._node_ids, new_nodes, "node")
                layouts[layout] = encode.int32(ids), encode.int32(layout.widths)
            ids, widths = zip(*[layouts[b.layout] for b in batch])
            parts = encode.block_parts(batch, ids, widths)
        else:
            cols = encode.batch_columns(batch)
            node_ids = _ids(cols[1], self._node_ids, new_nodes, "node")
            engine_ids = _ids(cols[2], self._engine_ids, new_engines, None)
            parts = [encode.encode_ticks(cols, node_ids, engine_ids)]
        if new_nodes or new_engines:
            self._send(wire.NAMES, wire.encode_json({
                "nodes": [[self._node_ids[n], n, self._clusters.get(n)] for n in new_nodes],
                "engines": [[self._engine_ids[e], e] for e in new_engines]}))
        self._send(wire.TICKS, *parts)

    def _send(self, kind: bytes, *parts: bytes) -> None:
        """Write one frame whose payload is ``parts`` end to end (written straight to the
        pipe, past ``stdin``'s buffer, which therefore stays empty)."""
        started = _time.monotonic()
        try:
            wire.write_frame(self._proc.stdin.fileno(), kind, parts)
        except (BrokenPipeError, ValueError, OSError):
            raise self._failure() from None
        if _time.monotonic() - started > 0.01:
            self.stalls += 1

    def _send_stale(self) -> None:
        """Timer thread: send a batch the tick loop left waiting (so a slow or stalled loop still loses < 1 s).

        Every ``batch_age`` it sends whatever waits if no batch went out
        meanwhile, so the tick loop itself never reads a clock.
        """
        seen = -1
        while not self._closed:
            _time.sleep(self._age)
            with self._lock:
                if self._batch and not self._closed and self._sent == seen:
                    try:
                        self._send_batch()
                    except RecorderError:
                        return  # the tick loop sees it on its next call
                seen = self._sent

    def _failure(self) -> RecorderError:
        """The error to raise for a writer that stopped: its reason is read once and kept, since
        one failure is met several times (by the timer thread or the tick loop, then by close,
        whose error is the one shown) and stderr can be read only once."""
        if self._reason is None:
            self._reason = self._writer_reason()
        return RecorderError(f"{self.path}: recording failed: {self._reason}")

    def _writer_reason(self) -> str:
        try:
            self._proc.wait(timeout=5)
            detail = self._proc.stderr.read().decode(errors="replace").strip().splitlines()
        except (subprocess.TimeoutExpired, ValueError):
            detail = []
        reasons = [line[len(FAILURE):] for line in detail if line.startswith(FAILURE)]
        reason = reasons[-1] if reasons else f"the writer process stopped (exit status {self._proc.returncode})"
        if not reasons and detail:  # it died before it could say why (an import failed, say)
            reason += f": {detail[-1].strip()}"
        hint = RUN_HINTS.get(failure_kind(reason))
        return f"{reason} ({hint})" if hint else reason


def _ids(names: tuple, ids: dict, new: list, required: str | None) -> list[int]:
    """Small integer ids of ``names``, giving unseen names the next ids (appended to ``new``).

    ``required`` names the field when None is not allowed for it.
    """
    out = list(map(ids.get, names))
    if None in out:
        for name in dict.fromkeys(n for n, i in zip(names, out) if i is None):
            if not isinstance(name, str) and (required or name is not None):
                raise TypeError(f"tick record field {required or 'engine'!r} must be a string, got {name!r}")
            ids[name] = max(ids.values(), default=0) + 1
            new.append(name)
        out = list(map(ids.get, names))
    return out


def _widen(pipe: Any) -> None:
    """Give the pipe to the writer 1 MiB (Linux's limit for unprivileged users): batches rarely wait, yet little is in flight."""
    try:
        import fcntl

        fcntl.fcntl(pipe.fileno(), fcntl.F_SETPIPE_SZ, _PIPE_BYTES)
    except (ImportError, AttributeError, OSError):
        pass  # other systems, or a lower limit: the default pipe still works, only with more waits


def _new_file(path: Path) -> None:
    """Create an empty log atomically: built beside ``path``, then linked into place."""
    if not path.parent.is_dir():
        raise LogFileError(path, "cannot be created: its folder does not exist", "Create the folder or choose another path.")
    try:
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".new", dir=path.parent)
    except OSError as exc:  # a folder that may not be written, a full disk
        raise sqlite_failure(path, exc, appending=True) from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; a log is an ordinary file
    conn = None
    try:
        conn = sqlite3.connect(tmp, isolation_level=None)
        schema.create(conn)
        conn.execute("PRAGMA journal_mode = WAL")
        conn.close()
        os.link(tmp, path)
    except FileExistsError:
        pass  # someone created it meanwhile: it is checked like any existing file
    except (OSError, sqlite3.Error) as exc:  # a full disk, a folder that may not be written ...
        if conn is not None:
            conn.close()
        raise sqlite_failure(path, exc, appending=True) from None
    finally:
        os.unlink(tmp)


def _open_for_writing(path: Path) -> sqlite3.Connection:
    """Check an existing log read-only, then open it for appending (migrating it forward).

    Every SQLite failure is a :class:`LogFileError` saying what it is (a full
    disk, a lock, permissions, damage) and what to do: :func:`sqlite_failure`.
    """
    version = header_version(path)
    open_readonly(path, integrity=True, appending=True).close()
    conn = None
    try:
        conn = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
        conn.execute("PRAGMA busy_timeout = 5000")
        conn.execute("PRAGMA journal_mode = WAL")
        conn.execute("PRAGMA synchronous = NORMAL")
        schema.migrate(conn, version)
    except sqlite3.Error as exc:
        if conn is not None:
            conn.close()
        raise sqlite_failure(path, exc, appending=True) from None
    return conn
