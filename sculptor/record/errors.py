"""The one error the recorder raises for a file it will not use."""

from __future__ import annotations


class LogFileError(Exception):
    """A log file that is missing, foreign, corrupted or too new.

    Carries the file and a hint so the CLI can print one clear message
    (what is wrong, where, and what to do) instead of a traceback.
    """

    def __init__(self, path: object, problem: str, hint: str) -> None:
        self.path = str(path)
        self.problem = problem
        self.hint = hint
        super().__init__(f"{self.path}: {problem}. {hint}")
