"""Turn a tick record (the runtime's dataclass or a mapping) into a table row.

Runs on the writer thread, so the tick loop only pays for one deque append.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np

#: Field names of a tick record, in ``ticks`` column order after ``session``.
TICK_FIELDS = (
    "time", "node", "engine", "sensors", "output", "prediction", "error", "region",
    "regions", "action_value", "best_action", "epsilon", "explored",
    "relative_action_value", "m_max", "idle",
)


def fields_of(record: Any) -> Mapping[str, Any]:
    """The record's fields as a mapping, for mappings, dataclasses and slotted objects."""
    if isinstance(record, Mapping):
        return record
    d = getattr(record, "__dict__", None)
    if d is not None:
        return d
    return {name: getattr(record, name, None) for name in TICK_FIELDS}


def scalar(value: Any) -> float | None:
    """A level as a float; a vector (several actuators) becomes its mean."""
    if value is None or isinstance(value, float):
        return value
    if isinstance(value, (int, bool)):
        return float(value)
    a = np.asarray(value, dtype=float)
    return float(a.mean()) if a.size else None


def vector(value: Any) -> str | None:
    """A vector as a JSON array (readable with SQLite's json functions)."""
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        value = value.ravel().tolist()
    elif isinstance(value, (int, float)):
        value = [value]
    return json.dumps([float(v) for v in value])


def integer(value: Any) -> int | None:
    """Counts, region ids and flags as SQLite integers."""
    return None if value is None else int(value)


def tick_row(session: int, node_id: int, f: Mapping[str, Any]) -> tuple:
    """One ``ticks`` row from a record's fields."""
    g = f.get
    return (
        session, float(f["time"]), node_id, g("engine"), vector(g("sensors")), scalar(g("output")),
        vector(g("prediction")), scalar(g("error")), integer(g("region")), integer(g("regions")),
        scalar(g("action_value")), scalar(g("best_action")), scalar(g("epsilon")),
        integer(g("explored")), scalar(g("relative_action_value")), scalar(g("m_max")), integer(g("idle")),
    )
