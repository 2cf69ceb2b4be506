"""Tick blocks: one rate-group tick of the runtime, every node's tick packed (docs/contracts.md "Tick records").

A group tick hands its sink one :class:`TickBlock`: every node's tick of
that group packed into bytes while the engines' results are fresh (about
1.5 µs per node tick, no Python object kept per tick, so nothing for
the garbage collector). The recorder sends the bytes on as they are; a sink
that wants one object per node tick asks the block for its
:meth:`~TickBlock.records`. The row layout is :data:`sculptor.contracts.ticks.ROW_FIELDS`.
"""

from __future__ import annotations

from array import array
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from sculptor.contracts.ticks import ENGINE_CODES, FIELDS, FLAG, INT, RESULT_FIELDS, ROW, ROW_FIELDS, TickRecord

_ENGINE_NAMES = {code: name for name, code in ENGINE_CODES.items()}
_NAN = float("nan")
_NO_RESULT = SimpleNamespace(**dict.fromkeys(RESULT_FIELDS, _NAN))  # a prescribed tick's learner fields
_INT_FIELDS = {f.name for f in FIELDS if f.kind is INT}
_BOOL_FIELDS = {f.name for f in FIELDS if f.kind is FLAG}
_ARRAY, _F8 = np.ndarray, np.dtype(float)


def _row_packer() -> Callable[..., bytes]:
    """``pack_row(time=, output=, error=, best_action=, engine=, prediction_length=, result=)``: one packed
    row, the packer's own values by name and the rest read from ``result`` (an engine's TickResult).

    Generated from :data:`ROW_FIELDS`, as dataclasses generate ``__init__``, so the row's order has one home
    and the tick loop pays what writing the attributes out by hand costs (an attrgetter's tuple unpacked
    into the call cost 0.3 µs more per node tick, a third more packing).
    """
    own = [name for name in ROW_FIELDS if name not in RESULT_FIELDS]
    values = [name if name in own else f"result.{name}" for name in ROW_FIELDS]
    namespace = {"pack": ROW.pack}
    exec(f"def pack_row({', '.join(own)}, result):\n    return pack({', '.join(values)})\n", namespace)
    return namespace["pack_row"]


_pack_row = _row_packer()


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

    ``rows`` holds one :data:`~sculptor.contracts.ticks.ROW` per node, in layout order; ``sensors`` the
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
             sensors: np.ndarray, engines: Iterable[float]) -> TickBlock:
        """The block of one group tick: each node's output level, its engine's tick result (None when no
        learner ticked; ``best_action`` becomes an output level like ``output``) and the code
        (:data:`~sculptor.contracts.ticks.ENGINE_CODES`) of the engine that set the output."""
        rows, predictions, pack_row = [], [], _pack_row
        for level, res, engine, lo, scale in zip(levels, results, engines, layout.action_lo, layout.action_scale):
            if res is None:
                rows.append(pack_row(time=time, output=level, error=_NAN, best_action=_NAN, engine=engine,
                                     prediction_length=-1.0, result=_NO_RESULT))
                continue
            prediction, best, error = res.prediction, res.best_action, res.error  # the engine's own arrays, inline:
            if type(prediction) is not _ARRAY or prediction.dtype is not _F8:
                prediction = np.asarray(prediction, dtype=float)
            predictions.append(prediction)  # joined below through the buffer protocol, no bytes per node
            best = ((best.item(0) if type(best) is _ARRAY else _first(best)) - lo) * scale
            rows.append(pack_row(time=time, output=level, error=_NAN if error is None else error,
                                 best_action=0.0 if best < 0.0 else 1.0 if best > 1.0 else best, engine=engine,
                                 prediction_length=prediction.size, result=res))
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
            if length < 0:  # no learner ticked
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
