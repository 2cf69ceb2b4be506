"""Frames between a Recorder and its writer process, and how the writer reads them.

A frame is one kind byte, a 4-byte length and a payload. A tick batch is raw
little-endian columns (see :func:`sculptor.record.encode.encode_ticks`): the
tick loop fills them with a few numpy calls per batch, and the writer reads
them with ``array`` alone, so the writer process never imports numpy (it
starts in a fraction of the time, on a core the run may need). No pickle.
"""

from __future__ import annotations

import json
import struct
from typing import Any, BinaryIO, NamedTuple

from sculptor.record.vectors import little, split

#: Field names of a tick record (docs/contracts.md "Tick records").
TICK_FIELDS = (
    "time", "node", "engine", "sensors", "output", "prediction", "error", "region",
    "regions", "action_value", "best_action", "epsilon", "explored",
    "relative_action_value", "m_max", "idle",
)
#: The float64 rows of a tick batch, in payload order: None travels as NaN, which SQLite binds as NULL,
#: and whole floats in the INTEGER columns are stored as integers (column affinity).
FLOAT_FIELDS = ("time", "output", "error", "region", "regions", "action_value", "best_action", "epsilon",
                "explored", "relative_action_value", "m_max", "idle")
#: The int32 rows after them: node id, engine id (0 for None), sensor and prediction lengths (-1 for None).
INT_ROWS = 4
#: A tick batch's header: rows, vector values.
BATCH = struct.Struct("<II")
_HEAD = struct.Struct("<cI")

TICKS, NAMES, EVENT, SNAPSHOT, FLUSH, END = b"T", b"N", b"E", b"S", b"F", b"X"


class TickBatch(NamedTuple):
    """A decoded tick batch, ready to bind: floats (NaN for None), ids, vectors as float64 blobs."""

    floats: dict[str, list[float]]
    nodes: list[int]
    engines: list[int]
    sensors: list[bytearray | None]
    predictions: list[bytearray | None]
    times: bytes    #: the time row, n little-endian float64 (for tick_blocks)
    outputs: bytes  #: the output row, likewise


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
    """A tick batch's columns (one C-level conversion per column; the vectors sliced out as blobs)."""
    n, m = BATCH.unpack_from(payload)
    f_end = BATCH.size + 8 * n * len(FLOAT_FIELDS)
    i_end = f_end + 4 * n * INT_ROWS
    floats = little("d", payload[BATCH.size:f_end]).tolist()
    ints = little("i", payload[f_end:i_end]).tolist()
    columns = {name: floats[k * n:(k + 1) * n] for k, name in enumerate(FLOAT_FIELDS)}
    blobs = split(bytearray(payload[i_end:i_end + 8 * m]), ints[2 * n:4 * n])
    out = BATCH.size + 8 * n
    return TickBatch(columns, ints[:n], ints[n:2 * n], blobs[:n], blobs[n:],
                     payload[BATCH.size:out], payload[out:out + 8 * n])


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
