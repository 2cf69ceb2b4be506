"""A pty proxy between the host and a board that injects link faults.

The host opens a stable path (a symlink, like a udev name) that leads to a
pseudo-terminal owned by the proxy; the proxy forwards bytes to and from the
board's own pty and, on the way, drops, corrupts, duplicates, delays and
reorders them, or "unplugs" (closes its pty, so the host sees an I/O error)
and "replugs" (a new pty behind the same path). Real bytes on real ptys:
what the host and firmware see is what a bad USB cable would give them.
"""

from __future__ import annotations

import errno
import heapq
import os
import selectors
import threading
import time
import tty
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class Faults:
    """Fault rates for one direction; probabilities are per byte unless stated."""

    drop: float = 0.0
    corrupt: float = 0.0
    duplicate: float = 0.0
    delay: float = 0.0  # seconds added to every chunk
    reorder: float = 0.0  # probability per chunk of being held back ...
    reorder_delay: float = 0.004  # ... by this long, so later chunks overtake it


@dataclass
class Counts:
    """What the proxy did to the bytes of one direction."""

    forwarded: int = 0
    dropped: int = 0
    corrupted: int = 0
    duplicated: int = 0
    reordered: int = 0


@dataclass
class _Direction:
    faults: Faults = field(default_factory=Faults)
    counts: Counts = field(default_factory=Counts)
    pending: list[tuple[float, int, bytes]] = field(default_factory=list)


def _open_raw(path: str) -> int:
    fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    tty.setraw(fd)
    return fd


class FaultProxy:
    """Forward bytes between ``board`` (a pty path) and a stable path ``link``.

    Parameters
    ----------
    board : str
        The board's pty path (the host firmware's serial port).
    link : pathlib.Path
        Where the host will open the proxy; recreated on every replug.
    seed : int
        Seed of the fault generator, so a failing run can be replayed.
    """

    def __init__(self, board: str, link: Path, seed: int = 0) -> None:
        self.link = Path(link)
        self._rng = np.random.default_rng(seed)
        self._board_fd = _open_raw(board)
        self._master: int | None = None
        self._slave: int | None = None
        self._plugs = 0  # bumped on every replug, so the forwarder re-registers
        self._lock = threading.Lock()
        self.to_board = _Direction()
        self.to_host = _Direction()
        self._seq = 0
        self._wake_r, self._wake_w = os.pipe()
        os.set_blocking(self._wake_r, False)
        self._running = True
        self.replug()
        self._thread = threading.Thread(target=self._run, name="fault-proxy", daemon=True)
        self._thread.start()

    # --- control ---------------------------------------------------------------
    def set_faults(self, direction: str = "both", **rates: float) -> None:
        """Set fault rates for ``"to_board"``, ``"to_host"`` or ``"both"`` directions."""
        with self._lock:
            for d in self._directions(direction):
                d.faults = Faults(**rates)
        self._wake()

    def clear(self) -> None:
        """Forward every byte faithfully again."""
        self.set_faults("both")

    def unplug(self) -> None:
        """Close the host's pty: its next read or write fails as on a pulled cable."""
        with self._lock:
            self._close_host_side()
            self.link.unlink(missing_ok=True)
            for d in (self.to_board, self.to_host):
                d.pending.clear()
        self._wake()

    def replug(self, board: str | None = None) -> None:
        """A fresh pty behind the same ``link`` path, as after plugging back in.

        With ``board``, another board's pty is behind it now (a swapped board).
        """
        with self._lock:
            self._close_host_side()
            if board is not None:
                os.close(self._board_fd)
                self._board_fd = _open_raw(board)
                self._plugs += 1
            master, slave = os.openpty()
            tty.setraw(slave)
            os.set_blocking(master, False)
            self._master, self._slave = master, slave
            self._plugs += 1
            tmp = self.link.with_name(self.link.name + ".tmp")
            tmp.unlink(missing_ok=True)
            tmp.symlink_to(os.ttyname(slave))
            os.replace(tmp, self.link)
        self._wake()

    @property
    def plugged(self) -> bool:
        return self._master is not None

    def close(self) -> None:
        """Stop forwarding and release every descriptor."""
        self._running = False
        self._wake()
        self._thread.join(timeout=2)
        with self._lock:
            self._close_host_side()
            self.link.unlink(missing_ok=True)
        for fd in (self._board_fd, self._wake_r, self._wake_w):
            os.close(fd)

    def __enter__(self) -> FaultProxy:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- internals --------------------------------------------------------------
    def _directions(self, direction: str) -> list[_Direction]:
        return {"to_board": [self.to_board], "to_host": [self.to_host],
                "both": [self.to_board, self.to_host]}[direction]

    def _close_host_side(self) -> None:
        for fd in (self._master, self._slave):
            if fd is not None:
                os.close(fd)
        self._master = self._slave = None

    def _wake(self) -> None:
        try:
            os.write(self._wake_w, b"x")
        except BlockingIOError:
            pass

    def _mangle(self, d: _Direction, data: bytes) -> bytes:
        """Apply drop, corrupt and duplicate to each byte of ``data``."""
        f, c = d.faults, d.counts
        if not (f.drop or f.corrupt or f.duplicate):
            return data
        out = bytearray()
        for byte in data:
            if self._rng.random() < f.drop:
                c.dropped += 1
                continue
            if self._rng.random() < f.corrupt:
                byte ^= int(self._rng.integers(1, 256))
                c.corrupted += 1
            out.append(byte)
            if self._rng.random() < f.duplicate:
                out.append(byte)
                c.duplicated += 1
        return bytes(out)

    def _enqueue(self, d: _Direction, data: bytes, now: float) -> None:
        data = self._mangle(d, data)
        if not data:
            return
        release = now + d.faults.delay
        if d.faults.reorder and self._rng.random() < d.faults.reorder:
            release += d.faults.reorder_delay
            d.counts.reordered += 1
        self._seq += 1
        heapq.heappush(d.pending, (release, self._seq, data))

    def _flush(self, d: _Direction, fd: int | None, now: float) -> None:
        while d.pending and d.pending[0][0] <= now:
            _, _, data = heapq.heappop(d.pending)
            if fd is None:
                continue
            try:
                os.write(fd, data)
                d.counts.forwarded += len(data)
            except OSError as exc:  # full buffer or a gone reader: the bytes are lost
                if exc.errno not in (errno.EAGAIN, errno.EIO):
                    raise
                d.counts.dropped += len(data)

    def _run(self) -> None:
        sel = selectors.DefaultSelector()
        sel.register(self._wake_r, selectors.EVENT_READ)
        registered: list[int] = []
        dead: set[int] = set()  # ends that reported EIO: watched again only after a replug
        plugs = -1
        while self._running:
            with self._lock:
                if plugs != self._plugs:
                    dead.clear()
                want = [fd for fd in (self._board_fd, self._master) if fd is not None and fd not in dead]
                if plugs != self._plugs or want != registered:
                    for fd in registered:
                        sel.unregister(fd)
                    for fd in want:
                        sel.register(fd, selectors.EVENT_READ)
                    registered, plugs = want, self._plugs
                due = [d.pending[0][0] for d in (self.to_board, self.to_host) if d.pending]
            timeout = max(0.0, min(due) - time.monotonic()) if due else 0.5
            events = sel.select(timeout)
            with self._lock:
                now = time.monotonic()
                for key, _ in events:
                    fd = key.fd
                    if fd == self._wake_r:
                        os.read(fd, 4096)
                        continue
                    data = _read(fd)
                    if data is None:  # the board's process is gone or the host side closed
                        dead.add(fd)
                        continue
                    if fd == self._board_fd:
                        self._enqueue(self.to_host, data, now)
                    elif fd == self._master:
                        self._enqueue(self.to_board, data, now)
                self._flush(self.to_board, self._board_fd, now)
                self._flush(self.to_host, self._master, now)
        sel.close()


def _read(fd: int) -> bytes | None:
    """Whatever is waiting on ``fd``; None once its other end has gone."""
    try:
        return os.read(fd, 65536) or None
    except BlockingIOError:
        return b""
    except OSError as exc:
        if exc.errno in (errno.EIO, errno.EBADF):
            return None
        raise
