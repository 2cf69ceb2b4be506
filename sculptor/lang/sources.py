"""Reading .sculpt files safely: size limit, text check, no tracebacks."""

from __future__ import annotations

from pathlib import Path

from sculptor.graph import Span
from sculptor.lang.diagnostics import Diagnostic, error

MAX_BYTES = 8 * 1024 * 1024


def check_text(data: bytes, path: str) -> tuple[str | None, Diagnostic | None]:
    """Decode bytes as UTF-8 .sculpt text, or explain why they are not."""
    start = Span(path, 1, 1, 1, 2)
    if len(data) > MAX_BYTES:
        return None, error("E002", f"The file is {len(data) // (1024 * 1024)} MB, more than the {MAX_BYTES // (1024 * 1024)} MB allowed.",
                           "Split the sculpture into several files joined with include, or use templates and repeat.", start)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        return None, error("E001", "The file is not UTF-8 text (it looks like binary data).",
                           "Check that this is the .sculpt file you meant; save it as UTF-8 text.", Span(path, line, col, line, col + 1))
    nul = text.find("\x00")
    if nul >= 0:
        line = text.count("\n", 0, nul) + 1
        col = nul - (text.rfind("\n", 0, nul) + 1) + 1
        return None, error("E001", "The file contains NUL bytes (it looks like binary data).",
                           "Check that this is the .sculpt file you meant.", Span(path, line, col, line, col + 1))
    return text.lstrip("\ufeff"), None


def read_source(path: str) -> tuple[str | None, Diagnostic | None]:
    """The text of a .sculpt file, or a diagnostic saying why it cannot be read."""
    try:
        p = Path(path)
        if p.is_dir():
            return None, error("E003", f"'{path}' is a directory, not a .sculpt file.", "Name a .sculpt file.", None)
        with p.open("rb") as fh:
            data = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        return None, error("E003", f"Cannot read '{path}': {exc.strerror or exc}.", "Check the path and its permissions.", None)
    return check_text(data, path)
