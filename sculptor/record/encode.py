"""The recorder's side of the wire: tick batches and snapshots into frame payloads.

Runs on the tick loop's thread once per batch. A batch of the runtime's
tick blocks is already packed: :func:`block_parts` only lists their bytes.
A batch of records (:meth:`sculptor.record.Recorder.tick`, for callers
outside the runtime) is packed the same way by :func:`encode_ticks`, in a
few C-level passes (attrgetter, zip, numpy from lists). The layout is
described and decoded in :mod:`sculptor.record.wire`.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from itertools import chain
from operator import attrgetter
from typing import Any

import numpy as np

from sculptor.contracts.ticks import ROW_FIELDS, TICK_FIELDS
from sculptor.record.arrays import to_npy
from sculptor.record.wire import BATCH, json_default

_INDEX = {name: i for i, name in enumerate(TICK_FIELDS)}
#: The record's own fields of a packed row, in ROW_FIELDS order, and where the row holds them;
#: the row's other two values are the engine's code and the prediction's length.
_OWN = [name for name in ROW_FIELDS if name in _INDEX and name != "engine"]
_OWN_COLUMNS = [_INDEX[name] for name in _OWN]
_OWN_AT = [ROW_FIELDS.index(name) for name in _OWN]
_ENGINE_AT, _LENGTH_AT, _TIME = ROW_FIELDS.index("engine"), ROW_FIELDS.index("prediction_length"), _OWN.index("time")
_get_fields = attrgetter(*TICK_FIELDS)


def record_fields(record: Any) -> tuple:
    """A tick record's fields in :data:`~sculptor.contracts.ticks.TICK_FIELDS` order (dataclass or mapping)."""
    try:
        return _get_fields(record)
    except AttributeError:  # a mapping (or an object missing a field: None for it)
        get = record.get if isinstance(record, Mapping) else lambda name: getattr(record, name, None)
        return tuple(get(name) for name in TICK_FIELDS)


def batch_columns(records: Sequence[Any]) -> list[tuple]:
    """The field columns of a batch of records (one C-level pass when all are dataclasses)."""
    try:
        rows = list(map(_get_fields, records))
    except AttributeError:
        rows = list(map(record_fields, records))
    return list(zip(*rows))


def encode_ticks(cols: Sequence[tuple], node_ids: Sequence[int], engine_ids: Sequence[int]) -> bytes:
    """A batch's field columns as one tick-batch payload (layout in :mod:`sculptor.record.wire`).

    None and NaN travel as NaN; a vector output (several actuators) as its mean.
    """
    floats = [cols[k] for k in _OWN_COLUMNS]
    try:
        matrix = np.array(floats, dtype=float)
    except (TypeError, ValueError):
        matrix = np.array([_scalar_column(c) for c in floats], dtype=float)
    if np.isnan(matrix[_TIME]).any():
        raise ValueError("a tick record has no time")
    (ls, fs), (lp, fp) = _vector_column(cols[_INDEX["sensors"]]), _vector_column(cols[_INDEX["prediction"]])
    rows = np.empty((len(node_ids), len(ROW_FIELDS)))  # one row per tick, as the runtime packs them
    rows[:, _OWN_AT] = matrix.T
    rows[:, _ENGINE_AT] = engine_ids
    rows[:, _LENGTH_AT] = lp
    return b"".join([BATCH.pack(len(node_ids), len(fs) + len(fp)), rows.tobytes(), int32(node_ids), int32(ls),
                     fs.tobytes(), fp.tobytes()])


def block_parts(blocks: Sequence[Any], node_ids: Sequence[bytes], widths: Sequence[bytes]) -> list[bytes]:
    """A batch of the runtime's tick blocks as the pieces of one tick-batch payload, in order: the
    blocks' own bytes, nothing joined or converted (the pipe write gathers them, :func:`wire.write_frame`).

    ``node_ids[k]`` and ``widths[k]`` are the ids of block ``k``'s nodes and
    their sensor counts, as :func:`int32` bytes.
    """
    rows = [b.rows for b in blocks]
    vectors = [b.sensors for b in blocks] + [b.predictions for b in blocks]
    head = BATCH.pack(sum(map(len, rows)) // (8 * len(ROW_FIELDS)), sum(map(len, vectors)) >> 3)
    return [head, *rows, *node_ids, *widths, *vectors]


def int32(values: Sequence[int]) -> bytes:
    """Integers as the payload's int32 bytes."""
    return np.array(values, np.intc).tobytes()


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
