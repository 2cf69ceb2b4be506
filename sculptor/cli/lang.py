"""`sculptor validate` and `sculptor compile` (and, from lang-B, `fmt` and `graph`)."""

from __future__ import annotations

import os

import click

from sculptor.cli import main
from sculptor.cli.console import data, err, out, report
from sculptor.cli.failures import compile_failure, compiled, write_output
from sculptor.cli.options import format_option, links_option, profile_option
from sculptor.errors import UserError
from sculptor.lang import check_file, diagnostics_json

_FILE = click.Path(exists=True, dir_okay=False)
#: `sculptor graph`'s formats by the output's extension.
_GRAPH_FORMATS = {"dot": "dot", "gv": "dot", "txt": "dot", "svg": "svg", "png": "png"}


def _summary(result) -> str:
    warnings = sum(1 for d in result.diagnostics if not d.is_error)
    extra = f", {_count(warnings, 'warning')}" if warnings else ""
    return f"{_count(result.nodes, 'node')}, {_count(result.links, 'link')}{extra}"


def _count(n: int, word: str) -> str:
    return f"{n} {word}{'s' if n != 1 else ''}"


@main.command()
@click.argument("files", nargs=-1, required=True, type=_FILE)
@links_option
@profile_option
@format_option("text", "json")
def validate(files: tuple[str, ...], links: str | None, profile: str | None, fmt: str) -> None:
    """Check .sculpt FILES and report every problem (exit 1 when any has errors, 2 for a --links or --profile
    that a file lacks)."""
    collected = []
    for path in files:
        result = check_file(path, links=links, profile=profile)
        collected.extend(result.diagnostics)
        if fmt == "json":
            continue
        report(result.diagnostics, result.sources)
        if result.ok:
            out.print(f"{path}: ok ({_summary(result)})")
    if fmt == "json":
        data(diagnostics_json(collected))
    if any(d.is_error for d in collected):
        raise compile_failure(collected)


@main.command("compile")
@click.argument("file", type=_FILE)
@links_option
@profile_option
@click.option("-o", "--output", type=click.Path(dir_okay=False, writable=True), default=None,
              help="Write the graph JSON here instead of to stdout.")
def compile_(file: str, links: str | None, profile: str | None, output: str | None) -> None:
    """Compile FILE to its runtime graph (canonical JSON)."""
    result = compiled(file, links, profile)
    text = result.graph.to_json()
    if output is None:
        data(text)
        return
    write_output(output, text.encode())
    err.print(f"{file}: wrote {output} ({_summary(result)})")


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
    from sculptor.lang.dot import render

    ext = os.path.splitext(output)[1].lower().lstrip(".") if output else ""
    named = _GRAPH_FORMATS.get(ext)
    if fmt is not None and named is not None and named != fmt:
        raise click.UsageError(f"{output} names a .{ext} file but --format is {fmt}; give the one you want")
    if fmt is None and ext and named is None:
        raise click.BadParameter(f"cannot draw a .{ext} file; name the output .dot, .gv, .txt, .svg or .png, "
                                 "or give --format", param_hint="'-o' / '--output'")
    fmt = fmt or named or "dot"
    if output is None and fmt != "dot":
        raise click.UsageError(f"--format {fmt} is binary; give -o OUT.{fmt}")
    result = compiled(file, links, profile)
    drawing = render(result.graph, fmt)
    if output is None:
        data(drawing.decode())
        return
    write_output(output, drawing)
    err.print(f"{file}: drew {output} ({_summary(result)})")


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
            report([problem])
            failed = True
            continue
        try:
            formatted = format_source(text, path)
        except ParseError as exc:
            report(exc.diagnostics, {path: text})
            failed = True
            continue
        if formatted == text:
            continue
        if check:
            out.print(f"{path}: would reformat")
            failed = True
        else:
            write_output(path, formatted.encode())
            out.print(f"{path}: reformatted")
    if failed:
        raise UserError()  # each file's problem is reported above
