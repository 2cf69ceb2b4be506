"""The recorder's side of the wire: tick batches and snapshots into frame payloads.

Runs on the tick loop's thread once per batch, so everything here is a few
C-level passes over the whole batch (attrgetter, zip, numpy from lists) and
no per-row Python code in the common case. :mod:`sculptor.record.wire`
describes the layout and decodes it.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from itertools import chain
from operator import attrgetter
from typing import Any

import numpy as np

from sculptor.record.arrays import to_npy
from sculptor.record.wire import BATCH, FLOAT_FIELDS, TICK_FIELDS, json_default

_INDEX = {name: i for i, name in enumerate(TICK_FIELDS)}
_FLOAT_COLUMNS = [_INDEX[name] for name in FLOAT_FIELDS]
_get_fields = attrgetter(*TICK_FIELDS)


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
    """A batch's field columns as one tick-batch payload (layout in :mod:`sculptor.record.wire`).

    None and NaN travel as NaN; a vector output (several actuators) as its mean.
    """
    floats = [cols[k] for k in _FLOAT_COLUMNS]
    try:
        matrix = np.array(floats, dtype="<f8")
    except (TypeError, ValueError):
        matrix = np.array([_scalar_column(c) for c in floats], dtype="<f8")
    if np.isnan(matrix[0]).any():
        raise ValueError("a tick record has no time")
    (ls, fs), (lp, fp) = _vector_column(cols[_INDEX["sensors"]]), _vector_column(cols[_INDEX["prediction"]])
    ints = np.array([node_ids, engine_ids, ls, lp], dtype="<i4")
    flat = np.concatenate([fs, fp]).astype("<f8", copy=False)
    return BATCH.pack(len(node_ids), len(flat)) + matrix.tobytes() + ints.tobytes() + flat.tobytes()


def encode_snapshot(node: str, time: float, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> bytes:
    """A JSON header line (node, time, meta, array names and sizes), then one ``.npy`` per array."""
    names = list(arrays)
    blobs = [to_npy(arrays[name]) for name in names]
    header = {"node": node, "time": time, "meta": meta, "arrays": names, "sizes": list(map(len, blobs))}
    return json.dumps(header, default=json_default).encode() + b"\n" + b"".join(blobs)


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
