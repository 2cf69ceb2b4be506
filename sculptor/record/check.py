"""Recognise a log file before using it, without ever modifying it.

The SQLite header is read as plain bytes first, so a file of another program,
a foreign SQLite database or a damaged file is refused before SQLite opens it
(opening could replay a journal or create side files). Only then is the file
opened read-only to check its integrity and its ``meta`` table.
"""

from __future__ import annotations

import sqlite3
import struct
from pathlib import Path

from sculptor.record.errors import LogFileError, damaged, integrity_problems, sqlite_failure
from sculptor.record.schema import APPLICATION_ID, SCHEMA_VERSION

_MAGIC = b"SQLite format 3\x00"


def header_version(path: Path) -> int:
    """Check the 100-byte header and return the file's schema version.

    Raises
    ------
    LogFileError
        The file is missing, not SQLite, another program's, or newer than
        this sculptor.
    """
    return _checked_version(path, _head(path))


def _head(path: Path) -> bytes:
    """The file's first 100 bytes; a missing or unreadable file is a LogFileError."""
    try:
        with path.open("rb") as fh:
            return fh.read(100)
    except FileNotFoundError:
        raise LogFileError(path, "no such log file", "Check the path, or record one with `sculptor simulate --log FILE`.") from None
    except IsADirectoryError:
        raise LogFileError(path, "is a directory, not a log file", "Give the path of a .sqlite log file.") from None
    except PermissionError:
        raise LogFileError(path, "cannot be read (permission denied)", "Check the file's permissions.") from None


def _checked_version(path: Path, head: bytes) -> int:
    if len(head) < 100 or not head.startswith(_MAGIC):
        raise LogFileError(
            path,
            "is not a sculptor log (not an SQLite database, or its header is damaged)",
            "Give a file written by `sculptor simulate --log` or `sculptor run --log`; the file was left untouched.",
        )
    user_version, = struct.unpack(">i", head[60:64])
    app_id, = struct.unpack(">i", head[68:72])
    if app_id != _signed(APPLICATION_ID):
        raise LogFileError(
            path,
            "is an SQLite database of another program, not a sculptor log",
            "Give a file written by `sculptor simulate --log` or `sculptor run --log`; the file was left untouched.",
        )
    if user_version > SCHEMA_VERSION:
        raise LogFileError(
            path,
            f"was written with log schema {user_version}, newer than this sculptor understands ({SCHEMA_VERSION})",
            "Upgrade sculptor to read it; the file was left untouched.",
        )
    if user_version < 1:
        raise LogFileError(path, "has no schema version (an unfinished or damaged sculptor log)", "Record a new log; the file was left untouched.")
    return user_version


def open_readonly(path: Path, *, integrity: bool = True, appending: bool = False) -> sqlite3.Connection:
    """Open a checked log read-only; optionally run ``PRAGMA quick_check``.

    A file in WAL mode with no ``-wal`` file beside it has no writer (a WAL
    connection keeps that file while open) and nothing to replay, so it is
    opened immutable: SQLite then creates no ``-wal``/``-shm`` files for it.
    Any SQLite failure becomes a :class:`LogFileError` (:func:`sqlite_failure`;
    ``appending``: the file is opened to add a session to it, which the hints say).
    """
    head = _head(path)
    _checked_version(path, head)
    # WAL mode (header bytes 18-19) with no -wal file beside it
    wal_without_journal = head[18:20] == b"\x02\x02" and not Path(f"{path}-wal").exists()
    mode = "ro&immutable=1" if wal_without_journal else "ro"
    conn = None
    try:
        conn = sqlite3.connect(f"{path.resolve().as_uri()}?mode={mode}", uri=True, isolation_level=None)
        if integrity:
            problems = [row[0] for row in conn.execute(f"PRAGMA quick_check({_PROBLEMS})")]
            if problems != ["ok"]:
                raise damaged(path, integrity_problems(problems, _PROBLEMS), appending=appending)
        row = conn.execute("SELECT value FROM meta WHERE key = 'program'").fetchone()
    except (sqlite3.Error, LogFileError) as exc:
        if conn is not None:
            conn.close()
        if isinstance(exc, LogFileError):
            raise
        raise sqlite_failure(path, exc, appending=appending) from None
    if row is None or row[0] != "sculptor":
        conn.close()
        raise LogFileError(path, "has sculptor's header but no sculptor meta table", "Record a new log; the file was left untouched.")
    return conn


#: Problems ``PRAGMA quick_check`` lists at most (the message names the first).
_PROBLEMS = 5


def _signed(value: int) -> int:
    return value - (1 << 32) if value >= 1 << 31 else value
