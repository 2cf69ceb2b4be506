"""The writer process: reads frames from stdin and writes them into the log.

Run by :class:`sculptor.record.Recorder` as ``python -m sculptor.record.writer
PATH SESSION INTERVAL RESTART``. A separate process keeps SQLite and the row
building off the tick loop's interpreter (the thesis' Data Saver was a
process for the same reason, appendix B.2). It commits at least every
INTERVAL seconds while frames arrive, lets the WAL start afresh every
RESTART seconds (:func:`_backfill`), commits and answers on stdout for a
flush frame, and commits everything at the end of stdin, also when the
recorder's process was killed, except a snapshot round cut short: each
round is one transaction of its own, committed only when it is complete.
"""

from __future__ import annotations

import functools
import json
import os
import queue
import signal
import sqlite3
import sys
import threading
import time
import traceback
from itertools import chain, repeat

from sculptor.contracts.ticks import TICK_FIELDS
from sculptor.record import wire
from sculptor.record.vectors import to_little

_TICK_COLUMNS = 1 + len(TICK_FIELDS)  # the session, then a tick record's fields
_TICK_ROW = "(" + ",".join("?" * _TICK_COLUMNS) + ")"
#: The columns an insert names, so it does not depend on the order a file holds them in.
_INSERT_COLUMNS = "(" + ", ".join(("session", *TICK_FIELDS)) + ")"
#: Rows per INSERT statement: a statement of many rows costs the writer a third less per row than
#: ``executemany`` of one row each (docs/benchmarks.md, ``## record``). 64 rows are 1,088 values, more
#: than the 999 variables SQLite builds before 3.32 allow, so the writer caps it by its build's limit.
_ROWS_PER_INSERT = 64
_INSERT_BLOCK = "INSERT INTO tick_blocks VALUES (?,?,?,?,?,?,?)"


class Writer:
    """Applies frames to an open log connection (one session)."""

    def __init__(self, conn: sqlite3.Connection, session: int) -> None:
        self.conn = conn
        self.session = session
        self.by_name: dict[str, int] = dict(conn.execute("SELECT name, id FROM nodes"))
        self.nodes = {nid: nid for nid in self.by_name.values()}  # recorder's node id -> nodes.id
        self.engines: dict[int, str] = {}
        limit = conn.getlimit(sqlite3.SQLITE_LIMIT_VARIABLE_NUMBER)
        self._rows_per_insert = max(1, min(_ROWS_PER_INSERT, limit // _TICK_COLUMNS))

    def apply(self, kind: bytes, payload: bytes) -> None:
        """Write one frame (inside the caller's transaction)."""
        if kind == wire.TICKS:
            self._ticks(payload)
        elif kind == wire.NAMES:
            names = json.loads(payload)
            for local, name, cluster in names["nodes"]:
                self.nodes[local] = self._node_id(name, cluster)
            self.engines.update({local: name for local, name in names["engines"]})
        elif kind == wire.EVENT:
            t, kind_, source, data = json.loads(payload)
            self.conn.execute("INSERT INTO events VALUES (?,?,?,?,?)", (self.session, t, kind_, source, json.dumps(data)))
        elif kind == wire.SNAPSHOT:
            self._snapshot(*wire.decode_snapshot(payload))
        elif kind == wire.END:
            ended = json.loads(payload)["ended"]
            self.conn.execute("UPDATE sessions SET ended = ? WHERE id = ?", (ended, self.session))
        else:
            raise ValueError(f"unknown frame kind {kind!r}")

    def _ticks(self, payload: bytes) -> None:
        batch = wire.decode_ticks(payload)
        f = batch.floats
        nodes = list(map(self.nodes.__getitem__, batch.nodes))
        by_name = {"node": nodes, "engine": map(self.engines.get, batch.engines), "sensors": batch.sensors,
                   "prediction": batch.predictions}
        columns = [repeat(self.session), *(by_name[name] if name in by_name else f[name] for name in TICK_FIELDS)]
        values = tuple(chain.from_iterable(zip(*columns)))  # row by row, in _INSERT_COLUMNS order
        step = self._rows_per_insert * _TICK_COLUMNS
        for start in range(0, len(values), step):
            chunk = values[start:start + step]
            self.conn.execute(_insert_ticks(len(chunk) // _TICK_COLUMNS), chunk)
        self.conn.execute(_INSERT_BLOCK, (self.session, min(f["time"]), max(f["time"]), len(nodes),
                                          to_little("i", nodes), to_little("d", f["time"]), to_little("d", f["output"])))

    def _snapshot(self, node: str, t: float, meta: str, arrays: list[tuple[str, bytes]]) -> None:
        nid = self._node_id(node, None)
        self.conn.execute("INSERT OR REPLACE INTO snapshots VALUES (?,?,?,?)", (self.session, nid, t, meta))
        self.conn.execute("DELETE FROM snapshot_arrays WHERE session = ? AND node = ?", (self.session, nid))
        self.conn.executemany("INSERT INTO snapshot_arrays VALUES (?,?,?,?)",
                              [(self.session, nid, name, data) for name, data in arrays])

    def _node_id(self, name: str, cluster: str | None) -> int:
        nid = self.by_name.get(name)
        if nid is None:
            nid = self.conn.execute("INSERT INTO nodes (name, cluster) VALUES (?, ?)",
                                    (name, cluster or name.split(".", 1)[0])).lastrowid
            self.by_name[name] = nid
        return nid


@functools.cache
def _insert_ticks(rows: int) -> str:
    """The INSERT statement of ``rows`` tick rows (a batch needs two sizes: full chunks and its rest)."""
    return f"INSERT INTO ticks {_INSERT_COLUMNS} VALUES " + ",".join([_TICK_ROW] * rows)


def _reader(stream, frames: queue.Queue) -> None:
    """Move frames from the pipe into a small queue; None marks the end."""
    while (item := wire.read_frame(stream)) is not None:
        frames.put(item)
    frames.put(None)


class Checkpointer:
    """Copies the WAL into the database every ``every`` seconds, on its own connection and thread.

    SQLite's automatic checkpoint runs inside the commit that fills the WAL
    and waits for its fsync: 20-95 ms on this machine's disk, long enough
    for the pipe to fill and the run to stall (docs/benchmarks.md, ``## record``).
    A passive checkpoint here never blocks the writer, which goes on appending;
    so it seldom lands in the moment SQLite needs to start the WAL afresh (no
    transaction open, every frame copied), and the writer makes that moment
    itself now and then (:func:`_backfill`).
    """

    def __init__(self, path: str, every: float = 1.0) -> None:
        self._conn = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
        self._every = every
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="sculptor-checkpoint", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(self._every):
            try:
                self._conn.execute("PRAGMA wal_checkpoint(PASSIVE)")
            except sqlite3.OperationalError:
                pass  # tried again next time; the writer's last act checkpoints everything (_leave_wal)

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self._conn.close()


def _backfill(conn: sqlite3.Connection) -> bool:
    """Copy what is left of the WAL into the database, between two of the writer's transactions;
    True when all of it is there, so the next transaction starts the WAL from its beginning.

    SQLite starts the WAL afresh only when a transaction begins with every
    frame copied. A writer that nearly always has a transaction open (frames
    arriving faster than it commits: the test bed simulated at 50 times real
    time or faster) seldom or never gives the Checkpointer's thread that
    moment, and the WAL grew as large as the log itself (177 MB after 32 s of
    a 4-hour test-bed simulation; in real time it stayed near 100 KB). Most
    frames are copied already, so this costs the rest and an fsync (20-95 ms
    here), which the pipe's buffer absorbs.
    """
    busy, frames, copied = conn.execute("PRAGMA wal_checkpoint(PASSIVE)").fetchone()
    return not busy and frames == copied


def run(path: str, session: int, interval: float, restart: float) -> None:
    """Write frames from stdin into ``path`` until stdin ends, committing every ``interval``
    seconds and starting the WAL afresh every ``restart`` seconds (wall clock)."""
    conn = sqlite3.connect(path, isolation_level=None)
    conn.execute("PRAGMA busy_timeout = 5000")
    conn.execute("PRAGMA synchronous = NORMAL")
    conn.execute("PRAGMA wal_autocheckpoint = 0")  # the Checkpointer's thread does it
    checkpointer = Checkpointer(path)
    writer = Writer(conn, session)
    frames: queue.Queue = queue.Queue(maxsize=8)  # bounded: the pipe fills and the recorder waits
    threading.Thread(target=_reader, args=(sys.stdin.buffer, frames), daemon=True).start()
    conn.execute("BEGIN")
    last = restarted = time.monotonic()
    dirty = False
    in_round = False  # between a ROUND and its ROUND_END frame: the open transaction holds that round only
    while True:
        try:
            item = frames.get(timeout=interval)
        except queue.Empty:
            item = ()
        if item is None:
            break
        if item:
            kind, payload = item
            if kind == wire.FLUSH:
                conn.execute("COMMIT")
                conn.execute("BEGIN")
                last, dirty = time.monotonic(), False
                sys.stdout.write(payload.decode() + "\n")
                sys.stdout.flush()
                continue
            if kind in (wire.ROUND, wire.ROUND_END):
                # A snapshot round is all or nothing: what came before it is committed first, then the
                # round is one transaction, committed when its last frame has arrived. A round cut short
                # (the disk fills, the run is killed) is never committed, so a reader or --resume sees
                # the previous round of every node, never a mix (docs/data.md, "snapshots").
                conn.execute("COMMIT")
                conn.execute("BEGIN")
                in_round, last, dirty = kind == wire.ROUND, time.monotonic(), False
                continue
            writer.apply(kind, payload)
            dirty = True
        if dirty and not in_round and time.monotonic() - last >= interval:
            conn.execute("COMMIT")
            last, dirty = time.monotonic(), False
            if last - restarted >= restart and _backfill(conn):
                restarted = last
            conn.execute("BEGIN")
    conn.execute("ROLLBACK" if in_round else "COMMIT")  # the recorder died in the middle of a round
    checkpointer.close()
    _leave_wal(conn)
    conn.close()


def _leave_wal(conn: sqlite3.Connection) -> None:
    """Put the finished log back in rollback-journal mode, so reading it later creates no
    -wal and -shm files beside it; a reader holding it open keeps it in WAL mode (harmless)."""
    conn.execute("PRAGMA busy_timeout = 0")
    try:
        conn.execute("PRAGMA journal_mode = DELETE")
    except sqlite3.OperationalError:
        pass


#: Prefix of the one stderr line that tells the recorder why the writer stopped.
FAILURE = "sculptor-writer-error: "

if __name__ == "__main__":
    # Ctrl-C and a closed terminal's SIGHUP reach the whole process group, and `systemctl stop`
    # sends SIGTERM to every process of the service: the run stops and closes its recorder,
    # which ends this process's input; dying here first would lose the last rows. It never
    # outlives its input.
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_IGN)
    try:
        run(sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]))
    except Exception as exc:  # the recorder turns this line into a RecorderError
        traceback.print_exc()
        sys.stderr.write(f"{FAILURE}{type(exc).__name__}: {exc}\n")
        sys.stderr.flush()
        os._exit(1)  # without waiting for the pipe-reader thread
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)  # the log is closed; the interpreter's teardown would delay the recorder's close by ~9 ms
