"""What a run emits: one TickRecord per node tick, events, and the sinks that take them.

The recorder (sculptor/record/) implements :class:`Sink`; the runtime only
knows this protocol, so a run without a recorder costs nothing and a test
can hash the trace instead of writing it.
"""

from __future__ import annotations

import hashlib
import json
import struct
from dataclasses import astuple, dataclass
from typing import Protocol

from sculptor.runtime.backend import Event


@dataclass
class TickRecord:
    """One node tick (docs/contracts.md "Tick records").

    ``sensors`` are the normalised inputs the engine saw (0..1), ``output`` the
    node's commanded output level. Prescribed ticks leave the learner fields
    None.
    """

    time: float
    node: str
    engine: str
    sensors: list[float]
    output: float
    prediction: list[float] | None = None
    error: float | None = None
    region: int | None = None
    regions: int | None = None
    action_value: float | None = None
    best_action: float | None = None
    epsilon: float | None = None
    explored: bool | None = None
    relative_action_value: float | None = None
    m_max: float | None = None
    idle: bool | None = None


class Sink(Protocol):
    """Where tick records and events go (the recorder implements this)."""

    def tick(self, record: TickRecord) -> None:
        """Take one node tick."""

    def event(self, event: Event) -> None:
        """Take one event (switch, trigger, fault, overrun ...)."""

    def close(self) -> None:
        """Flush and release; called once at the end of the run, also on Ctrl-C."""


def _canonical(value: object) -> bytes:
    """Bytes that identify a record field exactly (floats by their bit pattern)."""
    if isinstance(value, float):
        return b"f" + struct.pack("<d", value)
    if isinstance(value, (list, tuple)):
        return b"[" + b",".join(_canonical(v) for v in value) + b"]"
    return json.dumps(value).encode()


class TraceHash:
    """A sink that folds every record and event into one SHA-256: two runs match iff the digests do."""

    def __init__(self) -> None:
        self._h = hashlib.sha256()
        self.ticks = 0
        self.events = 0

    def tick(self, record: TickRecord) -> None:
        self.ticks += 1
        self._h.update(_canonical([_plain(v) for v in astuple(record)]))

    def event(self, event: Event) -> None:
        self.events += 1
        self._h.update(_canonical([event.time, event.kind, event.source]))
        self._h.update(json.dumps(event.detail, sort_keys=True, default=str).encode())

    def close(self) -> None:
        """Nothing to release."""

    def hexdigest(self) -> str:
        return self._h.hexdigest()


class ListSink:
    """A sink that keeps everything in memory (tests, notebooks, short runs)."""

    def __init__(self) -> None:
        self.records: list[TickRecord] = []
        self.events: list[Event] = []
        self.closed = False

    def tick(self, record: TickRecord) -> None:
        self.records.append(record)

    def event(self, event: Event) -> None:
        self.events.append(event)

    def close(self) -> None:
        self.closed = True


class Fanout:
    """Send everything to several sinks (a recorder and a trace hash, say)."""

    def __init__(self, *sinks: Sink) -> None:
        self.sinks = sinks

    def tick(self, record: TickRecord) -> None:
        for s in self.sinks:
            s.tick(record)

    def event(self, event: Event) -> None:
        for s in self.sinks:
            s.event(event)

    def close(self) -> None:
        for s in self.sinks:
            s.close()


def _plain(value: object) -> object:
    """numpy scalars -> Python scalars, so hashing does not depend on the numpy type."""
    item = getattr(value, "item", None)
    return item() if callable(item) and not isinstance(value, (list, tuple)) else value
