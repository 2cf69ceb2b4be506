"""The one error the recorder raises for a file it will not use, and the one place SQLite's failures become it.

:func:`sqlite_failure` turns any ``sqlite3.Error`` (or ``OSError``) met while
opening, checking, reading or appending to a log into a :class:`LogFileError`
that says what happened in words a user can act on: the disk is full, the
file is locked, cannot be written, or is damaged. Readers, the recorder and
``--resume`` all call it, so the same failure reads the same everywhere.
"""

from __future__ import annotations

import errno
import sqlite3

from sculptor.errors import UserError


class LogFileError(UserError):
    """A log file that is missing, foreign, damaged, too new, or cannot be written.

    Carries the file and a hint so the CLI can print one clear message
    (what is wrong, where, and what to do) instead of a traceback.
    """

    def __init__(self, path: object, problem: str, hint: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}", hint)

    def __str__(self) -> str:
        return f"{self.message}. {self.hint}"


#: What went wrong, by SQLite's primary result code (sqlite3.h).
_BY_CODE = {13: "full", 5: "locked", 6: "locked", 8: "access", 3: "access", 14: "access", 23: "access",
            10: "io", 11: "damaged", 26: "damaged", 16: "damaged"}
#: The same, by SQLite's message (for an error that carries no code, such as the writer's reason, a text).
_BY_MESSAGE = {"database or disk is full": "full", "database is locked": "locked",
               "database table is locked": "locked", "readonly database": "access",
               "unable to open database file": "access", "access permission denied": "access",
               "disk I/O error": "io"}
_BY_ERRNO = {errno.ENOSPC: "full", errno.EDQUOT: "full", errno.EACCES: "access", errno.EPERM: "access",
             errno.EROFS: "access"}


def failure_kind(exc: BaseException | str) -> str:
    """``full``, ``locked``, ``access``, ``io`` or ``damaged``: what an SQLite (or OS) failure means for a log."""
    if isinstance(exc, OSError):
        return _BY_ERRNO.get(exc.errno, "io")
    code = getattr(exc, "sqlite_errorcode", None)
    if code is not None and (code & 0xFF) in _BY_CODE:
        return _BY_CODE[code & 0xFF]
    text = str(exc)
    return next((kind for symptom, kind in _BY_MESSAGE.items() if symptom in text), "damaged")


_NEW_LOG = "record into a new log with --log NEW.sqlite"
_UNTOUCHED = "the file was left untouched"


def sqlite_failure(path: object, exc: BaseException, *, appending: bool = False) -> LogFileError:
    """The error for ``exc``, met while reading the log at ``path`` or (``appending``) adding a session to it.

    Never SQLite's bare message: each kind names the fix, and SQLite's own
    words stay in parentheses for a bug report.
    """
    detail = f"SQLite: {exc}"
    if isinstance(exc, OSError):
        detail = exc.strerror or str(exc)
    kind = failure_kind(exc)
    if kind == "full":
        if appending:
            return LogFileError(path, f"the disk holding it is full ({detail})",
                                "Free space on that disk, then run the same command again "
                                "(nothing recorded in the log so far is lost).")
        return LogFileError(path, f"could not be read: no space left for SQLite's temporary files ({detail})",
                            "Free space in the temporary folder (TMPDIR, else /var/tmp or /tmp), then run the "
                            f"same command again; {_UNTOUCHED}.")
    if kind == "locked":
        return LogFileError(path, f"is locked by another program ({detail})",
                            "Wait until the run or program using it has finished, then run the same command again"
                            + (f", or {_NEW_LOG}." if appending else "."))
    if kind == "access":
        return LogFileError(path, f"cannot be {'written' if appending else 'read'} ({detail})",
                            "Check the permissions of the file and of its folder (SQLite keeps -wal and -shm "
                            "files beside a log it writes)" + (f", or {_NEW_LOG}." if appending else "."))
    if kind == "io":
        return LogFileError(path, f"could not be {'read or written' if appending else 'read'} ({detail})",
                            "The disk may be failing, removed or full, or the file larger than this system "
                            "allows; check the disk, then run the same command again"
                            + (f", or {_NEW_LOG}." if appending else "."))
    return damaged(path, str(exc), appending=appending)


def damaged(path: object, detail: str, *, appending: bool = False) -> LogFileError:
    """The error for a log SQLite found damaged (``detail``: what SQLite said)."""
    fix = f"Restore it from a backup, or {_NEW_LOG} (whose nodes start with new engines)" if appending else \
        "Restore it from a backup"
    return LogFileError(path, f"is damaged (SQLite: {detail})", f"{fix}; {_UNTOUCHED}.")


def integrity_problems(rows: list[str], limit: int) -> str:
    """``PRAGMA quick_check(limit)``'s answer as one line: its first problem and how many more it found."""
    lines = [line.strip() for row in rows for line in row.splitlines()
             if line.strip() and not line.startswith("*** in database")]
    if not lines:
        return "its integrity check failed"
    more = len(lines) - 1
    if not more:
        return lines[0]
    return f"{lines[0]}, and {more}{' or more' if len(lines) >= limit else ''} other problem{'s' * (more > 1)}"


#: What to do when the writer stops during a run, by :func:`failure_kind` of its reason (SQLite's message).
RUN_HINTS = {
    "full": "free some space on the log's disk, or record elsewhere with --log",
    "io": "the disk may be full, removed or failing, or the file larger than this system allows;"
          " free some space or record elsewhere with --log",
}
