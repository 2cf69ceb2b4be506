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
    """One problem found in a .sculpt file, or in a command-line option that names part of it.

    ``option`` is set (and ``span`` is None) when the command line, not the
    file, is wrong: ``--links nosuch``. The CLI exits 2 for it, 1 for the rest.
    """

    code: str
    severity: Severity
    message: str
    hint: str
    span: Span | None
    option: str | None = None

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
            "option": self.option,
        }


def error(code: str, message: str, hint: str, span: Span | None, option: str | None = None) -> Diagnostic:
    return Diagnostic(code, "error", message, hint, span, option)


def warning(code: str, message: str, hint: str, span: Span | None) -> Diagnostic:
    return Diagnostic(code, "warning", message, hint, span)


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """' Did you mean 'x'?' for the closest candidate, or '' when none is close."""
    close = difflib.get_close_matches(word, sorted(set(candidates)), n=1, cutoff=0.6)
    return f" Did you mean '{close[0]}'?" if close else ""


#: diagnostics shown in full by :func:`render_diagnostics`; the rest are counted
MAX_SHOWN = 50


class _Lines:
    """Source lines by file, read and split once however many diagnostics point there."""

    def __init__(self, sources: Mapping[str, str]):
        self.sources = sources
        self.split: dict[str, list[str] | None] = {}

    def line(self, span: Span) -> str | None:
        if span.file not in self.split:
            text = self.sources.get(span.file)
            if text is None:
                try:
                    text = Path(span.file).read_text(encoding="utf-8", errors="replace")
                except OSError:
                    text = None
            self.split[span.file] = text.splitlines() if text is not None else None
        lines = self.split[span.file]
        return lines[span.line - 1] if lines is not None and 1 <= span.line <= len(lines) else None


def _block(d: Diagnostic, lines: _Lines) -> str:
    s = d.span
    where = f"{s.file}:{s.line}:{s.col}: " if s else f"{d.option}: " if d.option else ""
    out = [f"{where}{d.severity}[{d.code}]: {d.message}"]
    line = lines.line(s) if s else None
    if line is not None:
        # never echo control characters (a binary file) to the terminal
        shown = "".join(ch if ch.isprintable() else "\ufffd" for ch in line.expandtabs(1)[:200])
        width = 1
        if s.end_line == s.line and s.end_col > s.col:
            width = s.end_col - s.col
        width = max(1, min(width, len(shown) - s.col + 1))
        out.append(f"  {shown}")
        out.append("  " + " " * (s.col - 1) + "^" * width)
    if d.hint:
        out.append(f"  hint: {d.hint}")
    return "\n".join(out)


def _more(n: int, word: str) -> str:
    return f"{n:,} more {word}{'s' if n != 1 else ''}"


def render_diagnostics(diagnostics: Iterable[Diagnostic], sources: Mapping[str, str] | None = None,
                       limit: int | None = MAX_SHOWN) -> str:
    """Text form: `file:line:col: severity[code]: message`, the source line, a caret, the hint.

    Only the first `limit` diagnostics are shown (None: all); a last line
    counts the rest, as compilers do, so 10,000 errors stay readable.
    The text is plain: the CLI's consoles print it without markup or emoji.
    """
    diagnostics = list(diagnostics)
    shown = diagnostics if limit is None else diagnostics[:limit]
    lines = _Lines(sources or {})
    blocks = [_block(d, lines) for d in shown]
    rest = diagnostics[len(shown):]
    if rest:
        errors = sum(1 for d in rest if d.is_error)
        parts = [_more(errors, "error")] if errors else []
        parts += [_more(len(rest) - errors, "warning")] if len(rest) > errors else []
        blocks.append(f"... and {' and '.join(parts)}, not shown (the first {len(shown)} are above); "
                      "`sculptor validate --format json` lists every one.")
    return "\n".join(blocks) + ("\n" if blocks else "")


def diagnostics_json(diagnostics: Iterable[Diagnostic]) -> str:
    """JSON list for editors and CI."""
    return json.dumps([d.to_dict() for d in diagnostics], indent=2, sort_keys=True) + "\n"
