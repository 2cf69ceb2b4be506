"""One declared board over a whole run: exchanges, heartbeats, loss and reconnection.

The runtime calls :meth:`BoardSession.exchange` once per I/O cycle from its
single thread. A small keeper thread per board does the two things that must
not wait for the scheduler: it sends a heartbeat when the runtime has been
quiet (so the firmware's host-silence timeout only fires when the host is
really gone) and, after an unplug, an I/O error or missed replies, it
reconnects with exponential backoff, re-identifies, re-checks the firmware
version, re-configures and re-sends the current outputs. Meanwhile the
board's readings are marked stale and the rest of the sculpture runs on.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from sculptor.backends.teensy.errors import HardwareError
from sculptor.contracts.events import Event


class LinkError(Exception):
    """The link to a board failed: I/O error, unplug or no valid reply in time."""


class LinkTimeout(LinkError):
    """No valid reply (right sequence number, intact frame) within the timeout."""


class Link(Protocol):
    """A connected, identified and configured board (see link.py)."""

    def exchange(self, levels: Sequence[int]) -> tuple[list[float], frozenset[str]]:
        """Write all outputs (wire units); return all raw inputs and the board's notes
        (``limited``, ``timed_out``, ``sensor_fault``, ``output_fault``) since the last exchange."""

    def heartbeat(self) -> None:
        """Keep the board's host-silence timer from firing."""

    @property
    def rejected(self) -> int:
        """Frames from the board this link dropped: damaged, stray or late."""

    @property
    def warnings(self) -> tuple[str, ...]:
        """What the board's layout means for this wiring (outputs it limits like SMA wires)."""

    def close(self) -> None:
        """Release the port."""


@dataclass(frozen=True)
class LinkOptions:
    """Timing of a board link; the defaults suit USB CDC and a loaded pty.

    ``heartbeat_interval`` is a quarter of the firmware's default 200 ms
    host-silence timeout. Heartbeats stand in for a runtime that has not
    exchanged for at most ``heartbeat_for`` seconds: a host whose scheduler
    has hung must not keep the actuators on, so after that the board's own
    timeout makes it safe. ``backoff_max`` keeps recovery under a second once
    the board is back.
    """

    reply_timeout: float = 0.025
    heartbeat_interval: float = 0.05
    heartbeat_for: float = 2.0  # > the longest I/O period (1 s), so a slow runtime is not taken for a hung one
    max_misses: int = 3
    backoff_initial: float = 0.02
    backoff_max: float = 0.25


@dataclass
class LinkHealth:
    """What a live view and the recorder show about one board's link."""

    connected: bool = False
    exchanges: int = 0
    misses: int = 0
    connects: int = 0
    losses: int = 0
    rejected: int = 0  # frames dropped as damaged, stray or late, over the whole run
    last_error: str = ""
    rtts: deque[float] = field(default_factory=lambda: deque(maxlen=1000))

    def rtt_percentile(self, q: float) -> float:
        """Round-trip time percentile in seconds over the last 1,000 exchanges (nan if none)."""
        return float(np.percentile(self.rtts, q)) if self.rtts else float("nan")


Connector = Callable[[], Link]


class BoardSession:
    """The link to one board, kept alive and restored for the whole run.

    Parameters
    ----------
    name : str
        Declared board name (used in events and messages).
    connect : callable
        Opens, identifies, checks the version of and configures the board;
        returns a :class:`Link` or raises :class:`LinkError` /
        :class:`HardwareError`.
    safe_levels : sequence of int
        Wire levels of every output in its safe state, in wire order.
    inputs : int
        Number of raw inputs the board returns.
    options : LinkOptions
    """

    def __init__(
        self,
        name: str,
        connect: Connector,
        safe_levels: Sequence[int],
        inputs: int,
        options: LinkOptions = LinkOptions(),
    ) -> None:
        self.name = name
        self.options = options
        self.health = LinkHealth()
        self._connect = connect
        self._safe = list(safe_levels)
        self._levels = list(safe_levels)
        self._values = [0.0] * inputs
        self._notes: frozenset[str] = frozenset()
        self._seen = False  # any reading received yet
        self._miss_count = 0
        self._rejected_before = 0  # frames rejected by links dropped earlier in the run
        self._link: Link | None = None
        self._lock = threading.Lock()
        self._events: list[Event] = []
        self._wake = threading.Event()
        self._closed = False
        self.warnings: tuple[str, ...] = ()
        self._last_io = time.monotonic()
        self._last_runtime = time.monotonic()  # the runtime's last exchange (heartbeats do not count)
        self._t_ref = (0.0, time.monotonic())  # (run time, monotonic) of the last exchange
        self._thread: threading.Thread | None = None

    # --- lifecycle ---------------------------------------------------------------
    def start(self) -> None:
        """Connect now (errors propagate: a missing board stops the run before it starts)."""
        self._install(self._connect())
        self._thread = threading.Thread(target=self._keep, name=f"board-{self.name}", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop the keeper and release the port."""
        self._closed = True
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=2)
        with self._lock:
            self._drop(None)

    # --- runtime side ----------------------------------------------------------
    def exchange(self, levels: Sequence[int], t: float) -> tuple[list[float], bool, list[Event]]:
        """Send ``levels``, return (raw inputs, stale, events since the last call)."""
        with self._lock:
            self._last_runtime = time.monotonic()
            self._t_ref = (t, self._last_runtime)
            self._levels = list(levels)
            stale = not self._io(lambda link: self._read(link.exchange(self._levels)))
            events, self._events = self._events, []
            return list(self._values), stale or not self._seen, events

    def safe_state(self) -> bool:
        """Command every output to its safe state now; True when the board confirmed it."""
        with self._lock:
            self._levels = list(self._safe)
            return self._io(lambda link: self._read(link.exchange(self._levels)))

    @property
    def connected(self) -> bool:
        return self._link is not None

    # --- internals (callers hold the lock unless noted) ---------------------------
    def _read(self, result: tuple[list[float], frozenset[str]]) -> None:
        """Keep a reply's readings; an event for each condition the board newly reports."""
        self._values, notes = result
        self._seen = True
        for note in sorted(notes - self._notes):
            self._event("board", condition=note)
        self._notes = notes - {"timed_out"}  # a timeout is news every time it happens

    def _io(self, step: Callable[[Link], None]) -> bool:
        """Run one round trip on the link; account a miss or a loss on failure."""
        link = self._link
        if link is None:
            return False
        start = time.perf_counter()
        try:
            step(link)
        except LinkTimeout as exc:
            self.health.misses += 1
            self._miss_count += 1
            if self._miss_count >= self.options.max_misses:
                self._drop(f"{self._miss_count} replies missed ({exc})")
            return False
        except LinkError as exc:
            self._drop(str(exc))
            return False
        finally:
            self._last_io = time.monotonic()
            current = self._link.rejected if self._link is not None else 0  # a dropped link is counted in before
            self.health.rejected = self._rejected_before + current
        self._miss_count = 0
        self.health.exchanges += 1
        self.health.rtts.append(time.perf_counter() - start)
        return True

    def _now(self) -> float:
        """Run time now, extrapolated from the last exchange."""
        t, mono = self._t_ref
        return t + time.monotonic() - mono

    def _event(self, kind: str, **detail: object) -> None:
        self._events.append(Event(self._now(), kind, self.name, dict(detail)))

    def _drop(self, reason: str | None) -> None:
        """Forget the link (reason None: a normal close, no event)."""
        if self._link is not None:
            self._rejected_before += self._link.rejected
            try:
                self._link.close()
            except (OSError, LinkError):
                pass
            self._link = None
            self.health.connected = False
            if reason is not None:
                self.health.losses += 1
                self.health.last_error = reason
                self._event("stale", reason=reason)
                self._wake.set()

    def _install(self, link: Link) -> None:
        """Take a freshly connected link: re-send the current outputs, then use it."""
        with self._lock:
            self._link, self._miss_count = link, 0
            self.health.connected = True
            self.health.connects += 1
            if self.health.connects > 1:
                self._event("reconnect", connects=self.health.connects)
            else:
                for warning in link.warnings:
                    self._event("board", condition="layout", warning=warning)
            self.warnings = link.warnings
            self._io(lambda ln: self._read(ln.exchange(self._levels)))

    def _keep(self) -> None:
        """Keeper thread: heartbeats while connected, reconnection with backoff while not."""
        backoff = self.options.backoff_initial
        while not self._closed:
            if self._link is None:
                if self._wake.wait(backoff):
                    self._wake.clear()
                    if self._closed:
                        return
                try:
                    link = self._connect()
                except (LinkError, HardwareError, OSError) as exc:
                    with self._lock:
                        if str(exc) != self.health.last_error:
                            self._event("fault", reason=str(exc))
                        self.health.last_error = str(exc)
                    backoff = min(backoff * 2, self.options.backoff_max)
                    continue
                if self._closed:
                    link.close()
                    return
                self._install(link)
                backoff = self.options.backoff_initial
                continue
            now = time.monotonic()
            wait = self.options.heartbeat_interval - (now - self._last_io)
            if wait > 0 or now - self._last_runtime > self.options.heartbeat_for:
                self._wake.wait(max(wait, self.options.heartbeat_interval))
                self._wake.clear()
                continue
            with self._lock:
                if time.monotonic() - self._last_io >= self.options.heartbeat_interval:
                    self._io(lambda link: link.heartbeat())
