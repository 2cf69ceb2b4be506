"""What a run emits: one TickBlock per rate-group tick, events, and the sinks that take them.

A group tick hands the sink one :class:`TickBlock`: every node's tick of
that group as bytes. The CBLA engine packs its tick's scalars itself, from
its locals (:attr:`sculptor.cbla.engine.TickResult.row`), so a block only
joins bytes (no Python object kept per tick, so nothing for the garbage
collector). The recorder (sculptor/record/) sends the bytes on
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

from sculptor.cbla.result import RESULT_ROW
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


#: The float64 fields of a learning tick's packed row, in order: the engine's :data:`RESULT_ROW`
#: (docs/contracts.md "Tick records"). NaN stands for None; ``best_action`` is in action units.
ROW_FIELDS = ("error", "region", "regions", "action_value", "best_action", "epsilon", "explored",
              "relative_action_value", "m_max", "idle", "prediction_length")
#: The engine codes of a block's ``engines`` bytes.
ENGINE_CODES = {"cbla": 1, "prescribed": 2}
_ENGINE_NAMES = {code: name for name, code in ENGINE_CODES.items()}
_CBLA, _PRESCRIBED = ENGINE_CODES["cbla"], ENGINE_CODES["prescribed"]
_NAN = float("nan")
#: A prescribed tick's row: no learner fields, no prediction.
_PRESCRIBED_ROW = RESULT_ROW.pack(*[_NAN] * (len(ROW_FIELDS) - 1), -1.0)
_INT_FIELDS = {"region", "regions"}
_BOOL_FIELDS = {"explored", "idle"}
_ARRAY = np.ndarray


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

    Per node, in layout order: its engine's code in ``engines`` (one byte,
    :data:`ENGINE_CODES`), its output level in ``levels`` and its engine's
    :data:`ROW_FIELDS` in ``rows``; then ``sensors``, the nodes' normalised
    sensor vectors end to end, and ``predictions``, the learning nodes'
    predictions end to end (float64, the machine's byte order).
    """

    time: float
    layout: BlockLayout
    engines: bytes
    levels: bytes
    rows: bytes
    sensors: bytes
    predictions: bytes

    @classmethod
    def pack(cls, time: float, layout: BlockLayout, levels: Iterable[float], results: Iterable[Any],
             sensors: np.ndarray) -> TickBlock:
        """The block of one group tick: each node's output level and its engine's tick result
        (None for a prescribed tick). The CBLA engine packed its row already (:attr:`TickResult.row`):
        the block only joins the bytes."""
        results = list(results)
        rows = [_PRESCRIBED_ROW if res is None else res.row or _result_row(res) for res in results]
        # an engine that packs its row hands float64 arrays (joined through the buffer protocol below)
        predictions = [res.prediction if res.row else np.asarray(res.prediction, dtype=float)
                       for res in results if res is not None]
        return cls(time, layout, bytes([_CBLA if res is not None else _PRESCRIBED for res in results]),
                   array("d", levels).tobytes(), b"".join(rows), _float64_bytes(sensors), _join_floats(predictions))

    def records(self) -> list[TickRecord]:
        """One :class:`TickRecord` per node tick, in the group's node order.

        A NaN field comes back as None, as the log stores it (NULL): packing
        cannot tell an engine's own NaN from a field it does not have.
        """
        sensors, predictions, levels = _floats(self.sensors), _floats(self.predictions), _floats(self.levels)
        layout, out, s, p = self.layout, [], 0, 0
        rows = zip(layout.nodes, layout.widths, layout.action_lo, layout.action_scale, levels, self.engines,
                   RESULT_ROW.iter_unpack(self.rows))
        for node, width, lo, scale, level, code, row in rows:
            engine, seen, s = _ENGINE_NAMES[code], sensors[s:s + width], s + width
            if engine == "prescribed":
                out.append(TickRecord(self.time, node, engine, seen, level))
                continue
            fields = dict(zip(ROW_FIELDS, row))
            length = int(fields.pop("prediction_length"))
            fields["prediction"], p = predictions[p:p + length], p + length
            fields["best_action"] = action_level(fields["best_action"], lo, scale)
            for name, value in fields.items():
                if value != value:  # NaN: not measured
                    fields[name] = None
                elif name in _INT_FIELDS:
                    fields[name] = int(value)
                elif name in _BOOL_FIELDS:
                    fields[name] = bool(value)
            out.append(TickRecord(self.time, node, engine, seen, level, **fields))
        return out


def action_level(action: float, lo: float, scale: float) -> float:
    """An engine's action component as the node's output level: ``(a - lo) * scale``, clipped to 0..1."""
    level = (action - lo) * scale
    return 0.0 if level < 0.0 else 1.0 if level > 1.0 else level


def _result_row(res: Any) -> bytes:
    """The :data:`RESULT_ROW` of a tick result built without one (outside the CBLA engine)."""
    best = res.best_action
    best = best.item(0) if type(best) is _ARRAY else _first(best)
    return RESULT_ROW.pack(_NAN if res.error is None else res.error, res.region, res.regions, res.action_value,
                           best, res.epsilon, res.explored, res.relative_action_value, res.m_max, res.idle,
                           np.size(res.prediction))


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
