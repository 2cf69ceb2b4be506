"""Frames between a Recorder and its writer process, and how the writer reads them.

A frame is one kind byte, a 4-byte length and a payload. A tick batch
carries the runtime's packed tick blocks (:class:`sculptor.runtime.records.TickBlock`,
whose row layout this module repeats so that the writer imports neither
numpy nor the runtime), column after column: a header (rows n, vector
values m); n float64 times, n float64 outputs, n rows of :data:`ROW_FIELDS`
float64, n float64 action offsets and n float64 action scales (each row's
``best_action`` becomes an output level with them; a NaN offset: it is one
already), n int32 node ids, n
int32 sensor-vector lengths (-1: none), n engine-code bytes, then m float64:
every row's sensors, then every row's prediction. Numbers are in the
machine's byte order (both processes run on it); the writer stores vectors
little-endian. No pickle.
"""

from __future__ import annotations

import json
import struct
import sys
from array import array
from typing import Any, BinaryIO, NamedTuple

from sculptor.record.vectors import little, split

#: Field names of a tick record (docs/contracts.md "Tick records").
TICK_FIELDS = (
    "time", "node", "engine", "sensors", "output", "prediction", "error", "region",
    "regions", "action_value", "best_action", "epsilon", "explored",
    "relative_action_value", "m_max", "idle",
)
#: The float64 fields of a row (sculptor.runtime.records.ROW_FIELDS): None travels as NaN, which
#: SQLite binds as NULL, and whole floats in the INTEGER columns are stored as integers (column affinity).
ROW_FIELDS = ("error", "region", "regions", "action_value", "best_action", "epsilon", "explored",
              "relative_action_value", "m_max", "idle", "prediction_length")
#: A tick batch's header: rows, vector values.
BATCH = struct.Struct("=II")
_HEAD = struct.Struct("<cI")

TICKS, NAMES, EVENT, SNAPSHOT, FLUSH, END = b"T", b"N", b"E", b"S", b"F", b"X"


class TickBatch(NamedTuple):
    """A decoded tick batch, ready to bind: fields (NaN for None), ids, vectors as little-endian float64 blobs."""

    floats: dict[str, list[float]]
    nodes: list[int]
    engines: list[int]
    sensors: list[bytearray | None]
    predictions: list[bytearray | None]


def frame(kind: bytes, payload: bytes) -> bytes:
    """One frame's bytes."""
    return _HEAD.pack(kind, len(payload)) + payload


def read_frame(stream: BinaryIO) -> tuple[bytes, bytes] | None:
    """The next (kind, payload) from ``stream``; None at a clean end of stream."""
    head = stream.read(_HEAD.size)
    if len(head) < _HEAD.size:
        return None
    kind, size = _HEAD.unpack(head)
    payload = stream.read(size)
    if len(payload) < size:
        return None  # the sender died mid-frame: the partial frame is dropped
    return kind, payload


def decode_ticks(payload: bytes) -> TickBatch:
    """A tick batch's columns (a few C-level conversions for all rows; the vectors sliced out as blobs)."""
    n, m = BATCH.unpack_from(payload)
    width = len(ROW_FIELDS)
    columns = _Columns(payload, BATCH.size)
    times, outputs, rows = columns.take("d", n), columns.take("d", n), columns.take("d", n * width)
    lo, scale = columns.take("d", n), columns.take("d", n)
    nodes, widths, engines = columns.take("i", n), columns.take("i", n), columns.take("B", n)
    floats = {name: rows[k::width] for k, name in enumerate(ROW_FIELDS)}
    floats["time"], floats["output"] = times, outputs
    floats["best_action"] = list(map(_level, floats["best_action"], lo, scale))
    vectors = bytearray(payload[columns.at:columns.at + 8 * m])
    if sys.byteorder == "big":  # stored little-endian (docs/data.md): the same swap as reading them back
        vectors = bytearray(little("d", vectors).tobytes())
    blobs = split(vectors, [*widths, *map(int, floats.pop("prediction_length"))])
    return TickBatch(floats, nodes, engines, blobs[:n], blobs[n:])


class _Columns:
    """Reads a payload's columns one after the other, as Python lists."""

    def __init__(self, payload: bytes, at: int) -> None:
        self.payload, self.at = payload, at

    def take(self, code: str, count: int) -> list:
        values = array(code)
        end = self.at + values.itemsize * count
        values.frombytes(self.payload[self.at:end])
        self.at = end
        return values.tolist()


def _level(action: float, lo: float, scale: float) -> float:
    """sculptor.runtime.records.action_level, repeated here (the writer imports no numpy); a NaN
    offset marks a record's ``best_action``, which is a level already and is kept as it is."""
    if lo != lo:
        return action
    level = (action - lo) * scale
    return 0.0 if level < 0.0 else 1.0 if level > 1.0 else level


def encode_json(value: Any) -> bytes:
    """A JSON payload (names, events, flush and end frames)."""
    return json.dumps(value, default=json_default).encode()


def decode_snapshot(payload: bytes) -> tuple[str, float, str, list[tuple[str, bytes]]]:
    """(node, time, meta JSON text, [(array name, .npy bytes)]) of a snapshot frame.

    The frame is a JSON header line naming the arrays and their byte sizes, then the ``.npy`` files.
    """
    head, _, rest = payload.partition(b"\n")
    header = json.loads(head)
    arrays, start = [], 0
    for name, size in zip(header["arrays"], header["sizes"]):
        arrays.append((name, rest[start:start + size]))
        start += size
    return header["node"], float(header["time"]), json.dumps(header["meta"]), arrays


def json_default(value: Any) -> Any:
    """JSON for numpy scalars and arrays inside meta/event data (without importing numpy here)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    return str(value)
