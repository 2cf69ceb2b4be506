"""Diagnostics are data: a code, a severity, one sentence of what is wrong,
one of what to do, and the span it points at. One renderer prints them."""

from __future__ import annotations

import difflib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Literal, Mapping

from sculptor.graph import Span

Severity = Literal["error", "warning"]


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in a .sculpt file."""

    code: str
    severity: Severity
    message: str
    hint: str
    span: Span | None

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

    def to_dict(self) -> dict:
        s = self.span
        return {
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
            "hint": self.hint,
            "file": s.file if s else None,
            "line": s.line if s else None,
            "col": s.col if s else None,
            "end_line": s.end_line if s else None,
            "end_col": s.end_col if s else None,
        }


def error(code: str, message: str, hint: str, span: Span | None) -> Diagnostic:
    return Diagnostic(code, "error", message, hint, span)


def warning(code: str, message: str, hint: str, span: Span | None) -> Diagnostic:
    return Diagnostic(code, "warning", message, hint, span)


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """' Did you mean 'x'?' for the closest candidate, or '' when none is close."""
    close = difflib.get_close_matches(word, sorted(set(candidates)), n=1, cutoff=0.6)
    return f" Did you mean '{close[0]}'?" if close else ""


def _source_line(span: Span, sources: Mapping[str, str]) -> str | None:
    text = sources.get(span.file)
    if text is None:
        try:
            text = Path(span.file).read_text(encoding="utf-8", errors="replace")
        except OSError:
            return None
    lines = text.splitlines()
    if 1 <= span.line <= len(lines):
        return lines[span.line - 1]
    return None


def render_diagnostics(diagnostics: Iterable[Diagnostic], sources: Mapping[str, str] | None = None) -> str:
    """Text form: `file:line:col: severity[code]: message`, the source line, a caret, the hint."""
    sources = sources or {}
    blocks = []
    for d in diagnostics:
        s = d.span
        where = f"{s.file}:{s.line}:{s.col}: " if s else ""
        lines = [f"{where}{d.severity}[{d.code}]: {d.message}"]
        line = _source_line(s, sources) if s else None
        if line is not None:
            # never echo control characters (a binary file) to the terminal
            shown = "".join(ch if ch.isprintable() else "\ufffd" for ch in line.expandtabs(1)[:200])
            width = 1
            if s.end_line == s.line and s.end_col > s.col:
                width = s.end_col - s.col
            width = max(1, min(width, len(shown) - s.col + 1))
            lines.append(f"  {shown}")
            lines.append("  " + " " * (s.col - 1) + "^" * width)
        if d.hint:
            lines.append(f"  hint: {d.hint}")
        blocks.append("\n".join(lines))
    return "\n".join(blocks) + ("\n" if blocks else "")


def diagnostics_json(diagnostics: Iterable[Diagnostic]) -> str:
    """JSON list for editors and CI."""
    return json.dumps([d.to_dict() for d in diagnostics], indent=2, sort_keys=True) + "\n"
