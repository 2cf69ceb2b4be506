"""Frames between a Recorder and its writer process, and how the writer reads them.

A frame is one kind byte, a 4-byte length and a payload. A tick batch is
the runtime's packed rows as they came (:class:`sculptor.contracts.blocks.TickBlock`,
rows of :data:`sculptor.contracts.ticks.ROW_FIELDS`, a module this one reads
without numpy or the runtime): a header (rows n, vector values m), n rows of
:data:`ROW_FIELDS` float64, n int32 node ids, n int32 sensor-vector lengths
(-1: none), then m float64: every row's sensors, then every row's
prediction. Numbers are in the machine's byte order (both processes run on
it); the writer stores vectors little-endian. No pickle.
"""

from __future__ import annotations

import json
import os
import struct
import sys
from array import array
from collections.abc import Sequence
from typing import Any, BinaryIO, NamedTuple

from sculptor.contracts.ticks import ROW_FIELDS
from sculptor.record.vectors import little, split

#: A tick batch's header: rows, vector values.
BATCH = struct.Struct("=II")
_HEAD = struct.Struct("<cI")
_IOV_MAX = os.sysconf("SC_IOV_MAX") if "SC_IOV_MAX" in getattr(os, "sysconf_names", {}) else 16

TICKS, NAMES, EVENT, SNAPSHOT, FLUSH, END = b"T", b"N", b"E", b"S", b"F", b"X"
#: A snapshot round's first and last frames: between them only SNAPSHOT frames, which the writer
#: stores in one transaction of their own, committed at ROUND_END or not at all (docs/data.md).
ROUND, ROUND_END = b"B", b"R"


class TickBatch(NamedTuple):
    """A decoded tick batch, ready to bind: fields (NaN for None), ids, vectors as little-endian float64 blobs."""

    floats: dict[str, list[float]]
    nodes: list[int]
    engines: list[int]
    sensors: list[bytearray | None]
    predictions: list[bytearray | None]


def write_frame(fd: int, kind: bytes, parts: Sequence[bytes]) -> None:
    """Write one frame, whose payload is ``parts`` end to end, to the file descriptor ``fd``.

    The pieces are gathered by the kernel (``writev``) rather than joined here:
    a tick batch is ~90 KB in ~130 pieces, which joining copied three times.
    """
    buffers = [_HEAD.pack(kind, sum(map(len, parts))), *parts]
    while buffers:
        chunk = buffers[:_IOV_MAX]
        written = _gather(fd, chunk)
        if written == sum(map(len, chunk)):
            del buffers[:_IOV_MAX]
            continue
        # a signal interrupted the write part of the way: go on from the first byte not written
        views = list(map(memoryview, buffers))
        for k, view in enumerate(views):
            if written < len(view):
                buffers = [view[written:], *views[k + 1:]]
                break
            written -= len(view)


def _write_joined(fd: int, buffers: list) -> int:
    """``writev`` where the system has none (Windows): the buffers joined, then written."""
    return os.write(fd, b"".join(buffers))


_gather = getattr(os, "writev", _write_joined)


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
    """A tick batch's columns (one C-level conversion for all rows; the vectors sliced out as blobs).

    None travels as NaN, which SQLite binds as NULL, and whole floats in the
    INTEGER columns are stored as integers (column affinity).
    """
    n, m = BATCH.unpack_from(payload)
    width = len(ROW_FIELDS)
    f_end = BATCH.size + 8 * n * width
    i_end = f_end + 8 * n
    values = array("d")
    values.frombytes(payload[BATCH.size:f_end])
    rows = values.tolist()
    floats = {name: rows[k::width] for k, name in enumerate(ROW_FIELDS)}
    ints = array("i")
    ints.frombytes(payload[f_end:i_end])
    vectors = bytearray(payload[i_end:i_end + 8 * m])
    if sys.byteorder == "big":  # stored little-endian (docs/data.md): the same swap as reading them back
        vectors = bytearray(little("d", vectors).tobytes())
    lengths = [*ints[n:].tolist(), *map(int, floats.pop("prediction_length"))]
    blobs = split(vectors, lengths)
    return TickBatch(floats, ints[:n].tolist(), list(map(int, floats.pop("engine"))), blobs[:n], blobs[n:])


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
