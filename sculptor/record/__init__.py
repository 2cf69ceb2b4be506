"""Recording runs into SQLite: sessions, node ticks, events and engine snapshots.

See docs/data.md for the file format and docs/contracts.md ("Recorder") for
how the runtime uses it.
"""

from sculptor.record.errors import LogFileError
from sculptor.record.reader import LogReader, Session, latest_snapshots
from sculptor.record.recorder import Recorder, RecorderError
from sculptor.record.schema import SCHEMA_VERSION
from sculptor.record.session import SessionInfo
from sculptor.record.snapshots import Snapshot

__all__ = [
    "LogFileError", "LogReader", "Recorder", "RecorderError", "SCHEMA_VERSION", "Session",
    "SessionInfo", "Snapshot", "latest_snapshots",
]
