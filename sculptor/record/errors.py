"""The one error the recorder raises for a file it will not use."""

from __future__ import annotations

from sculptor.errors import UserError


class LogFileError(UserError):
    """A log file that is missing, foreign, corrupted or too new.

    Carries the file and a hint so the CLI can print one clear message
    (what is wrong, where, and what to do) instead of a traceback.
    """

    def __init__(self, path: object, problem: str, hint: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}", hint)

    def __str__(self) -> str:
        return f"{self.message}. {self.hint}"
