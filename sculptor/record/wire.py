"""Frames between a Recorder and its writer process: tick batches as numpy columns.

A frame is one kind byte, a 4-byte length and a payload. Tick batches travel
as ``.npy`` columns (``allow_pickle=False`` on both sides), so the tick loop
pays a few vectorised conversions per batch instead of per-row Python work,
and no pickle is ever involved.
"""

from __future__ import annotations

import io
import json
import struct
from collections.abc import Mapping, Sequence
from itertools import chain
from operator import attrgetter
from typing import Any, BinaryIO

import numpy as np

#: Field names of a tick record (docs/contracts.md "Tick records").
TICK_FIELDS = (
    "time", "node", "engine", "sensors", "output", "prediction", "error", "region",
    "regions", "action_value", "best_action", "epsilon", "explored",
    "relative_action_value", "m_max", "idle",
)
_SCALARS = ("output", "error", "region", "regions", "action_value", "best_action", "epsilon", "explored",
            "relative_action_value", "m_max", "idle")
_INTEGERS = frozenset({"region", "regions", "explored", "idle"})
_INDEX = {name: i for i, name in enumerate(TICK_FIELDS)}
_get_fields = attrgetter(*TICK_FIELDS)
_HEAD = struct.Struct("<cI")

TICKS, NAMES, EVENT, SNAPSHOT, FLUSH, END = b"T", b"N", b"E", b"S", b"F", b"X"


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


def record_fields(record: Any) -> tuple:
    """A tick record's 16 fields in :data:`TICK_FIELDS` order (dataclass or mapping)."""
    try:
        return _get_fields(record)
    except AttributeError:  # a mapping (or an object missing a field: None for it)
        get = record.get if isinstance(record, Mapping) else lambda name: getattr(record, name, None)
        return tuple(get(name) for name in TICK_FIELDS)


def batch_columns(records: Sequence[Any]) -> list[tuple]:
    """The 16 field columns of a batch of records (one C-level pass when all are dataclasses)."""
    try:
        rows = list(map(_get_fields, records))
    except AttributeError:
        rows = list(map(record_fields, records))
    return list(zip(*rows))


def encode_ticks(cols: Sequence[tuple], node_ids: Sequence[int], engine_ids: Sequence[int]) -> bytes:
    """A batch's field columns as three ``.npy`` arrays (None and NaN travel as NaN).

    A (3 + 11, n) float matrix of time, node id, engine id and the scalar
    fields; a (2, n) int matrix of vector lengths (-1 for None); the vectors'
    values concatenated.
    """
    scalars = [cols[_INDEX[name]] for name in _SCALARS]
    try:
        matrix = np.array([cols[0], node_ids, engine_ids, *scalars], dtype=float)
    except (TypeError, ValueError):  # a vector output (several actuators): stored as its mean
        matrix = np.array([cols[0], node_ids, engine_ids, *map(_scalar_column, scalars)], dtype=float)
    if np.isnan(matrix[0]).any():
        raise ValueError("a tick record has no time")
    (ls, fs), (lp, fp) = _vector_column(cols[_INDEX["sensors"]]), _vector_column(cols[_INDEX["prediction"]])
    buf = io.BytesIO()
    np.save(buf, matrix, allow_pickle=False)
    np.save(buf, np.array([ls, lp], dtype=np.int32), allow_pickle=False)
    np.save(buf, np.concatenate([fs, fp]), allow_pickle=False)
    return buf.getvalue()


def decode_ticks(payload: bytes) -> tuple[list, list, list, list[list], list[list], list[list]]:
    """Columns of a batch: times, node ids, engine ids, scalar columns, sensors, predictions.

    Scalar columns come back as Python lists with None for NaN (integers as int).
    """
    buf = io.BytesIO(payload)
    matrix, lengths, flat = (np.load(buf, allow_pickle=False) for _ in range(3))
    times = matrix[0].tolist()
    nodes, engines = matrix[1].astype(np.int64).tolist(), matrix[2].astype(np.int64).tolist()
    scalars = []
    for name, a in zip(_SCALARS, matrix[3:]):
        missing = np.isnan(a)
        values = np.where(missing, 0, a).astype(np.int64).tolist() if name in _INTEGERS else a.tolist()
        scalars.append([None if m else v for v, m in zip(values, missing.tolist())] if missing.any() else values)
    values = flat.tolist()
    vectors, end = [], 0
    for row in lengths.tolist():
        column = []
        for n in row:
            column.append(None if n < 0 else values[end:end + n])
            end += max(n, 0)
        vectors.append(column)
    return times, nodes, engines, scalars, vectors[0], vectors[1]


def scalar_names() -> tuple[str, ...]:
    """The scalar columns' names, in :func:`decode_ticks` order."""
    return _SCALARS


def encode_json(value: Any) -> bytes:
    """A JSON payload (names, events, flush and end frames)."""
    return json.dumps(value, default=_plain).encode()


def encode_snapshot(node: str, time: float, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> bytes:
    """A JSON header line, then one ``.npy`` per array in the header's order."""
    buf = io.BytesIO()
    names = list(arrays)
    buf.write(json.dumps({"node": node, "time": time, "meta": meta, "arrays": names}, default=_plain).encode() + b"\n")
    for name in names:
        np.save(buf, np.asarray(arrays[name]), allow_pickle=False)
    return buf.getvalue()


def decode_snapshot(payload: bytes) -> tuple[str, float, str, list[tuple[str, bytes]]]:
    """(node, time, meta JSON text, [(array name, .npy bytes)])."""
    head, _, rest = payload.partition(b"\n")
    header = json.loads(head)
    buf = io.BytesIO(rest)
    arrays = []
    for name in header["arrays"]:
        start = buf.tell()
        np.lib.format.read_array(buf, allow_pickle=False)
        arrays.append((name, rest[start:buf.tell()]))
    return header["node"], float(header["time"]), json.dumps(header["meta"]), arrays


def _scalar_column(col: Sequence[Any]) -> np.ndarray:
    try:
        return np.array(col, dtype=float)
    except (TypeError, ValueError):
        return np.array([_mean(v) for v in col], dtype=float)


def _mean(v: Any) -> float:
    if v is None:
        return float("nan")
    a = np.asarray(v, dtype=float)
    return float(a.mean()) if a.size else float("nan")


def _vector_column(col: Sequence[Any]) -> tuple[list[int], np.ndarray]:
    try:  # the common case: every record has a flat list (or 1-D array)
        return list(map(len, col)), np.fromiter(chain.from_iterable(col), dtype=float)
    except (TypeError, ValueError):
        pass
    vectors = [np.ravel(v) if isinstance(v, np.ndarray) else ((v,) if isinstance(v, (int, float)) else v) for v in col]
    lengths = [-1 if v is None else len(v) for v in vectors]
    flat = np.fromiter(chain.from_iterable(v for v in vectors if v is not None), dtype=float)
    return lengths, flat


def _plain(value: Any) -> Any:
    """JSON for numpy scalars and arrays inside meta/event data."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)
