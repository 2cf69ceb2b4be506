"""The two consoles every command shares: data to stdout, diagnostics to stderr.

Neither console ever interprets what it prints: rich's markup (``[bold]``),
emoji codes (``:100:``, ``:fire:``) and highlighting are off, so a user's
file name, line number or source line is printed exactly as it is. Styling
is given explicitly (``rich.text.Text(..., style=...)``) where it is wanted.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable, Mapping

from rich.console import Console

if TYPE_CHECKING:
    from sculptor.lang.diagnostics import Diagnostic

_PLAIN = dict(highlight=False, soft_wrap=True, markup=False, emoji=False)

out = Console(**_PLAIN)
err = Console(stderr=True, **_PLAIN)


def report(diagnostics: Iterable[Diagnostic], sources: Mapping[str, str] | None = None) -> None:
    """Print diagnostics to stderr in the one text form (the first ones in full, then a count)."""
    from sculptor.lang.diagnostics import render_diagnostics  # the compiler loads only for commands that compile

    text = render_diagnostics(diagnostics, sources)
    if text:
        err.print(text, end="")


def data(text: str) -> None:
    """Write data (JSON, DOT, CSV) to stdout as it is, without rich's rendering (fast for megabytes)."""
    out.file.write(text)
    out.file.flush()
