"""The one driver of the compiler: parse -> resolve -> check -> lower.

This is the only place the stages meet. Each stage reports all of its
errors; a later stage never runs on a result with errors, so one typo does
not cascade. Nothing that is read from a file escapes as a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sculptor.gcpause import paused_gc
from sculptor.graph import Graph, Span
from sculptor.lang.check import check
from sculptor.lang.diagnostics import Diagnostic, error
from sculptor.lang.lower import lower
from sculptor.lang.resolve import resolve


@dataclass
class CompileResult:
    """The graph (None when there are errors, or when only checked), the
    diagnostics, the source texts read, and the size of the sculpture."""

    graph: Graph | None
    diagnostics: list[Diagnostic]
    sources: dict[str, str] = field(default_factory=dict)
    nodes: int = 0
    links: int = 0

    @property
    def ok(self) -> bool:
        return not any(d.is_error for d in self.diagnostics)


def _stages(path: str, sources: dict[str, str], links: str | None, profile: str | None,
            lowered: bool) -> tuple[Graph | None, list[Diagnostic], tuple[int, int]]:
    resolved, diags = resolve(path, sources)
    if any(d.is_error for d in diags):
        return None, diags, (0, 0)
    checked, more = check(resolved, links=links, profile=profile)
    diags += more
    if any(d.is_error for d in diags):
        return None, diags, (0, 0)
    return (lower(checked) if lowered else None), diags, (len(checked.nodes), len(checked.links))


def _order(diags: list[Diagnostic]) -> list[Diagnostic]:
    def key(d: Diagnostic):
        s = d.span
        return (s.file, s.line, s.col, d.code) if s else ("", 0, 0, d.code)

    return sorted(dict.fromkeys(diags), key=key)


def compile_file(path: str, links: str | None = None, profile: str | None = None) -> CompileResult:
    """Compile the .sculpt file at `path` (with its includes) to a runtime graph.

    Parameters
    ----------
    path
        The main file; includes are relative to the file that names them.
    links, profile
        The link set and parameter profile to choose (default: the header's
        `default_links` / `default_profile`, else the first link set and no profile).
    """
    return _run(str(path), {}, links, profile, lowered=True)


def check_file(path: str, links: str | None = None, profile: str | None = None) -> CompileResult:
    """Every diagnostic of the file at `path`, as :func:`compile_file` reports them,
    without building the graph (`sculptor validate`); the result's graph is None."""
    return _run(str(path), {}, links, profile, lowered=False)


def compile_source(text: str, path: str = "<string>", links: str | None = None, profile: str | None = None) -> CompileResult:
    """Compile .sculpt text as if it were the file `path`."""
    return _run(path, {path: text}, links, profile, lowered=True)


def _run(path: str, sources: dict[str, str], links: str | None, profile: str | None, lowered: bool) -> CompileResult:
    try:
        with paused_gc():
            graph, diags, size = _stages(path, sources, links, profile, lowered)
    except RecursionError:
        graph, size, diags = None, (0, 0), [error("E004", "The sculpture is nested too deeply to compile.",
                                    "Flatten the nesting of templates, repeats and brackets.", Span(path, 1, 1, 1, 2))]
    except Exception as exc:  # noqa: BLE001 - a compiler bug must still not reach the user as a traceback
        graph, size, diags = None, (0, 0), [error("E999", f"Internal compiler error ({type(exc).__name__}: {exc}).",
                                    "This is a bug in sculptor; please report it with the file that caused it.", None)]
    return CompileResult(graph, _order(diags), sources, *size)
