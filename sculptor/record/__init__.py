"""Recording runs into SQLite: sessions, node ticks, events and engine snapshots.

See docs/data.md for the file format and docs/contracts.md ("Recorder") for
how the runtime uses it. The names are imported when first used, so the
writer process (``python -m sculptor.record.writer``) starts without numpy.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_HOMES = {
    "LogFileError": "errors", "LogReader": "reader", "Session": "reader", "latest_snapshots": "reader",
    "Recorder": "recorder", "RecorderError": "recorder", "SCHEMA_VERSION": "schema",
    "SessionInfo": "session", "Snapshot": "snapshots",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'sculptor.record' has no attribute {name!r}")
    return getattr(import_module(f"sculptor.record.{home}"), name)
