"""Sinks of the runtime's own: a trace hash, a list in memory, a fan-out to several.

The runtime only knows the :class:`~sculptor.contracts.sink.Sink` protocol
(sculptor/contracts/), so a run without a recorder packs nothing and a test
can hash the trace instead of writing it.
"""

from __future__ import annotations

import hashlib
import json
import struct
from dataclasses import astuple

from sculptor.contracts.blocks import TickBlock
from sculptor.contracts.events import Event
from sculptor.contracts.sink import Sink
from sculptor.contracts.ticks import TickRecord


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
        self.node_ticks = 0
        self.events = 0

    def ticks(self, block: TickBlock) -> None:
        for record in block.records():
            self.node_ticks += 1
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
    """A sink that keeps everything in memory (tests, notebooks, short runs).

    It keeps the blocks and unpacks them into :attr:`records` when asked, so
    a run on the wall clock does not spend its ticks unpacking.
    """

    def __init__(self) -> None:
        self.blocks: list[TickBlock] = []
        self.events: list[Event] = []
        self.closed = False
        self._records: list[TickRecord] = []
        self._unpacked = 0  # blocks already in _records

    @property
    def records(self) -> list[TickRecord]:
        """Every node tick so far, in the order they ran."""
        for block in self.blocks[self._unpacked:]:
            self._records.extend(block.records())
        self._unpacked = len(self.blocks)
        return self._records

    def ticks(self, block: TickBlock) -> None:
        self.blocks.append(block)

    def event(self, event: Event) -> None:
        self.events.append(event)

    def close(self) -> None:
        self.closed = True


class Fanout:
    """Send everything to several sinks (a recorder and a trace hash, say)."""

    def __init__(self, *sinks: Sink) -> None:
        self.sinks = sinks

    def ticks(self, block: TickBlock) -> None:
        for s in self.sinks:
            s.ticks(block)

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
