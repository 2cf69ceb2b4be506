"""`sculptor validate` and `sculptor compile` (and, from lang-B, `fmt` and `graph`)."""

from __future__ import annotations

import os
import sys

import click

from sculptor.cli import main
from sculptor.cli.console import err, out
from sculptor.cli.options import format_option, links_option, profile_option
from sculptor.lang import compile_file, diagnostics_json, render_diagnostics

_FILE = click.Path(exists=True, dir_okay=False)
#: `sculptor graph`'s formats by the output's extension.
_GRAPH_FORMATS = {"dot": "dot", "gv": "dot", "svg": "svg", "png": "png"}


def _summary(result) -> str:
    g = result.graph
    warnings = sum(1 for d in result.diagnostics if not d.is_error)
    extra = f", {warnings} warning{'s' if warnings != 1 else ''}" if warnings else ""
    return f"{len(g.nodes)} nodes, {len(g.links)} links{extra}"


@main.command()
@click.argument("files", nargs=-1, required=True, type=_FILE)
@links_option
@profile_option
@format_option("text", "json")
def validate(files: tuple[str, ...], links: str | None, profile: str | None, fmt: str) -> None:
    """Check .sculpt FILES and report every problem (exit 1 when any has errors)."""
    failed = False
    collected = []
    for path in files:
        result = compile_file(path, links=links, profile=profile)
        failed |= not result.ok
        if fmt == "json":
            collected.extend(result.diagnostics)
            continue
        if result.diagnostics:
            err.print(render_diagnostics(result.diagnostics, result.sources), markup=False, end="")
        if result.ok:
            out.print(f"{path}: ok ({_summary(result)})", markup=False)
    if fmt == "json":
        out.print(diagnostics_json(collected), markup=False, end="")
    sys.exit(1 if failed else 0)


@main.command("compile")
@click.argument("file", type=_FILE)
@links_option
@profile_option
@click.option("-o", "--output", type=click.Path(dir_okay=False, writable=True), default=None,
              help="Write the graph JSON here instead of to stdout.")
def compile_(file: str, links: str | None, profile: str | None, output: str | None) -> None:
    """Compile FILE to its runtime graph (canonical JSON)."""
    result = compile_file(file, links=links, profile=profile)
    if result.diagnostics:
        err.print(render_diagnostics(result.diagnostics, result.sources), markup=False, end="")
    if not result.ok:
        sys.exit(1)
    text = result.graph.to_json()
    if output is None:
        out.print(text, markup=False, end="")
        return
    try:
        with open(output, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        err.print(f"error: cannot write {output}: {exc.strerror or exc}", markup=False)
        sys.exit(1)
    err.print(f"{file}: wrote {output} ({_summary(result)})", markup=False)


def _write_or_exit(path: str, data: bytes) -> None:
    try:
        with open(path, "wb") as fh:
            fh.write(data)
    except OSError as exc:
        err.print(f"error: cannot write {path}: {exc.strerror or exc}", markup=False)
        sys.exit(1)


@main.command("graph")
@click.argument("file", type=_FILE)
@links_option
@profile_option
@click.option("--format", "fmt", type=click.Choice(["dot", "svg", "png"]), default=None,
              help="Output format (default: the output's extension if it is one of these, else dot).")
@click.option("-o", "--output", type=click.Path(dir_okay=False, writable=True), default=None,
              help="Write the drawing here (default: DOT text to stdout).")
def graph_(file: str, links: str | None, profile: str | None, fmt: str | None, output: str | None) -> None:
    """Draw FILE's nodes grouped by cluster, with shared sensors and links."""
    from sculptor.lang.dot import GraphvizError, render

    ext = os.path.splitext(output)[1].lower().lstrip(".") if output else ""
    named = _GRAPH_FORMATS.get(ext)
    if fmt is not None and named is not None and named != fmt:
        err.print(f"error: {output} names a .{ext} file but --format is {fmt}; give the one you want", markup=False)
        sys.exit(2)
    fmt = fmt or named or "dot"
    result = compile_file(file, links=links, profile=profile)
    if result.diagnostics:
        err.print(render_diagnostics(result.diagnostics, result.sources), markup=False, end="")
    if not result.ok:
        sys.exit(1)
    if output is None and fmt != "dot":
        err.print(f"error: --format {fmt} is binary; give -o OUT.{fmt}", markup=False)
        sys.exit(2)
    try:
        data = render(result.graph, fmt)
    except GraphvizError as exc:
        err.print(f"error: {exc}", markup=False)
        sys.exit(1)
    if output is None:
        out.print(data.decode(), markup=False, end="")
        return
    _write_or_exit(output, data)
    err.print(f"{file}: drew {output} ({_summary(result)})", markup=False)


@main.command("fmt")
@click.argument("files", nargs=-1, required=True, type=_FILE)
@click.option("--check", is_flag=True, help="Change nothing; exit 1 if any file is not in canonical layout.")
def fmt_(files: tuple[str, ...], check: bool) -> None:
    """Rewrite .sculpt FILES in canonical layout (comments kept)."""
    from sculptor.lang import ParseError
    from sculptor.lang.fmt import format_source
    from sculptor.lang.sources import read_source

    failed = False
    for path in files:
        text, problem = read_source(path)
        if problem is not None:
            err.print(render_diagnostics([problem]), markup=False, end="")
            failed = True
            continue
        try:
            formatted = format_source(text, path)
        except ParseError as exc:
            err.print(render_diagnostics(exc.diagnostics, {path: text}), markup=False, end="")
            failed = True
            continue
        if formatted == text:
            continue
        if check:
            out.print(f"{path}: would reformat", markup=False)
            failed = True
        else:
            _write_or_exit(path, formatted.encode())
            out.print(f"{path}: reformatted", markup=False)
    sys.exit(1 if failed else 0)
