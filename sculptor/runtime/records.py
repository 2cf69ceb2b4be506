"""What a run emits: one TickBlock per rate-group tick, events, and the sinks that take them.

A group tick hands the sink one :class:`TickBlock`: every node's tick of
that group packed into bytes while the engines' results are fresh (about
1.5 µs per node tick, no Python object kept per tick, so nothing for
the garbage collector). The recorder (sculptor/record/) sends the bytes on
as they are; a sink that wants one object per node tick asks the block for
its :meth:`~TickBlock.records`. The runtime only knows the :class:`Sink`
protocol, so a run without a recorder packs nothing and a test can hash the
trace instead of writing it.
"""

from __future__ import annotations

import hashlib
import json
import struct
from array import array
from collections.abc import Iterable
from dataclasses import astuple, dataclass
from typing import Any, Protocol

import numpy as np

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


#: The float64 fields of a packed tick row, in order (docs/contracts.md "Tick records"): the
#: record's scalars (NaN for None), then the engine's code and the prediction's length (-1: none).
ROW_FIELDS = ("time", "output", "error", "region", "regions", "action_value", "best_action", "epsilon",
              "explored", "relative_action_value", "m_max", "idle", "engine", "prediction_length")
#: One packed row, in the machine's byte order (a block goes from the run to its recorder's writer on this machine).
ROW = struct.Struct(f"={len(ROW_FIELDS)}d")
#: The engine codes of packed rows.
ENGINE_CODES = {"cbla": 1, "prescribed": 2}
_ENGINE_NAMES = {code: name for name, code in ENGINE_CODES.items()}
_CBLA, _PRESCRIBED = float(ENGINE_CODES["cbla"]), float(ENGINE_CODES["prescribed"])
_NAN = float("nan")
_INT_FIELDS = {"region", "regions"}
_BOOL_FIELDS = {"explored", "idle"}
_ARRAY, _F8 = np.ndarray, np.dtype(float)


@dataclass(frozen=True, eq=False)
class BlockLayout:
    """What every block of one rate group shares (one object per group, compared by identity).

    ``widths`` are the nodes' numbers of sensors; ``action_lo`` and
    ``action_scale`` map an engine's first action component onto the node's
    output level 0..1.
    """

    nodes: tuple[str, ...]
    widths: tuple[int, ...]
    action_lo: tuple[float, ...]
    action_scale: tuple[float, ...]


@dataclass(frozen=True)
class TickBlock:
    """One rate-group tick: every node of ``layout`` ticked at ``time`` (docs/contracts.md "Tick records").

    ``rows`` holds one :data:`ROW` per node, in layout order; ``sensors`` the
    nodes' normalised sensor vectors end to end and ``predictions`` the
    learning nodes' predictions end to end (float64, the machine's byte order).
    """

    time: float
    layout: BlockLayout
    rows: bytes
    sensors: bytes
    predictions: bytes

    @classmethod
    def pack(cls, time: float, layout: BlockLayout, levels: Iterable[float], results: Iterable[Any],
             sensors: np.ndarray) -> TickBlock:
        """The block of one group tick: each node's output level and its engine's tick result
        (None for a prescribed tick; ``best_action`` becomes an output level like ``output``)."""
        rows, predictions, pack = [], [], ROW.pack
        for level, res, lo, scale in zip(levels, results, layout.action_lo, layout.action_scale):
            if res is None:
                rows.append(pack(time, level, _NAN, _NAN, _NAN, _NAN, _NAN, _NAN, _NAN, _NAN, _NAN, _NAN, _PRESCRIBED,
                                 -1.0))
                continue
            prediction, best, error = res.prediction, res.best_action, res.error  # the engine's own arrays, inline:
            if type(prediction) is not _ARRAY or prediction.dtype is not _F8:
                prediction = np.asarray(prediction, dtype=float)
            predictions.append(prediction)  # joined below through the buffer protocol, no bytes per node
            best = ((best.item(0) if type(best) is _ARRAY else _first(best)) - lo) * scale
            rows.append(pack(time, level, _NAN if error is None else error, res.region, res.regions,
                             res.action_value, 0.0 if best < 0.0 else 1.0 if best > 1.0 else best, res.epsilon,
                             res.explored, res.relative_action_value, res.m_max, res.idle, _CBLA, prediction.size))
        return cls(time, layout, b"".join(rows), _float64_bytes(sensors), _join_floats(predictions))

    def records(self) -> list[TickRecord]:
        """One :class:`TickRecord` per node tick, in the group's node order.

        A NaN field comes back as None, as the log stores it (NULL): packing
        cannot tell an engine's own NaN from a field it does not have.
        """
        sensors, predictions = _floats(self.sensors), _floats(self.predictions)
        out, s, p = [], 0, 0
        for node, width, row in zip(self.layout.nodes, self.layout.widths, ROW.iter_unpack(self.rows)):
            fields = dict(zip(ROW_FIELDS, row))
            engine, length = _ENGINE_NAMES[int(fields.pop("engine"))], int(fields.pop("prediction_length"))
            seen, s = sensors[s:s + width], s + width
            if engine == "prescribed":
                out.append(TickRecord(fields["time"], node, engine, seen, fields["output"]))
                continue
            fields["prediction"], p = predictions[p:p + length], p + length
            for name, value in fields.items():
                if value != value:  # NaN: not measured
                    fields[name] = None
                elif name in _INT_FIELDS:
                    fields[name] = int(value)
                elif name in _BOOL_FIELDS:
                    fields[name] = bool(value)
            out.append(TickRecord(node=node, engine=engine, sensors=seen, **fields))
        return out


def _first(x: Any) -> float:
    """A scalar from an engine field that may be a sequence of actions (its first)."""
    return float(np.asarray(x, dtype=float).reshape(-1)[0])


def _join_floats(arrays: list[np.ndarray]) -> bytes:
    """float64 arrays end to end (a non-contiguous one is copied first)."""
    try:
        return b"".join(arrays)
    except TypeError:  # bytes.join takes only contiguous buffers
        return b"".join([a.tobytes() for a in arrays])  # tobytes copies any layout in C order


def _float64_bytes(x: Any) -> bytes:
    """A vector as float64 bytes (a float64 array as it is; tobytes copies any layout in C order)."""
    return np.asarray(x, dtype=float).tobytes()


def _floats(data: bytes) -> list[float]:
    """float64 bytes in the machine's order as Python floats (a TickRecord's lists)."""
    a = array("d")
    a.frombytes(data)
    return a.tolist()


class Sink(Protocol):
    """Where tick blocks and events go (the recorder implements this)."""

    def ticks(self, block: TickBlock) -> None:
        """Take one rate-group tick (the sink may keep the block: nothing in it changes later)."""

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
