"""`sculptor analyze`, `plot` and `export`: thin commands over sculptor.analysis."""

from __future__ import annotations

import csv
import io
import json
import sys

import click
from rich.table import Table

from sculptor.analysis.activation import Report, analyze as analyze_log
from sculptor.analysis.errors import AnalysisError
from sculptor.analysis.export import export_csv
from sculptor.analysis.plots import KINDS, image_format, plot as plot_log
from sculptor.analysis.ratings import Sample, read_ratings
from sculptor.cli import main
from sculptor.cli.console import err, out
from sculptor.cli.failures import cannot_write
from sculptor.cli.options import DURATION
from sculptor.cli.recording import say_if_slow_to_check

class Point(click.ParamType):
    """A position ``x,y`` or ``x,y,z``."""

    name = "x,y[,z]"

    def convert(self, value, param, ctx):
        try:
            point = tuple(float(v) for v in value.split(","))
        except ValueError:
            point = ()
        if len(point) not in (2, 3):
            self.fail(f"{value!r} is not a position; write x,y or x,y,z (e.g. 1.5,2)", param, ctx)
        return point


def _image(ctx: click.Context, param: click.Parameter, value: str) -> str:
    """-o of ``plot``: an image format it can write, refused before the log is read (exit 2)."""
    try:
        image_format(value)
    except AnalysisError as exc:
        raise click.BadParameter(str(exc)) from None
    return value


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--session", type=int, help="Session id (default: the newest).")
@click.option("--from", "start", type=DURATION, help="Window start, run time (e.g. 450s).")
@click.option("--to", "end", type=DURATION, help="Window end, run time (e.g. 480s).")
@click.option("--trigger", type=DURATION, help="Trigger time: the window is --trigger .. --trigger + --window.")
@click.option("--window", type=DURATION, default="30 s", show_default=True, help="Window length after --trigger.")
@click.option("--bin", "width", type=DURATION, default="1 s", show_default=True, help="Bin width (the time step).")
@click.option("--nodes", "select", help="Only nodes whose name matches this glob (e.g. '*.light*').")
@click.option("--sample", "sample_times", type=DURATION, multiple=True, help="Sample time for eq. 5.5-5.8 (repeatable).")
@click.option("--ratings", type=click.Path(dir_okay=False), help="CSV time,rating[,x,y[,z]]: samples with ratings (Pearson r).")
@click.option("--visitor", type=Point(),
              help="Visitor position for the proximal metrics (eq. 5.7, 5.8): x,y on the floor or x,y,z.")
@click.option("--format", "fmt", type=click.Choice(["table", "json", "csv"]), default="table", show_default=True)
def analyze(file, session, start, end, trigger, window, width, select, sample_times, ratings, visitor, fmt):
    """Activation, latency and variety of a logged run.

    Activation follows thesis equations 5.1-5.8.

    The table and JSON give the window's average total activation and per-cluster
    activation (plus sample metrics and correlations when asked), the latency
    from cone entries to the first output change and the action entropy and
    repetition rate (docs/cbla.md "Reflex"); CSV gives the per-bin series.
    """
    if trigger is not None:
        if start is not None or end is not None:
            raise click.UsageError("give either --trigger (with --window) or --from/--to, not both")
        if not window > 0:
            raise click.BadParameter("the window after --trigger must be longer than zero, e.g. 30s",
                                     param_hint="'--window'")
        start, end = trigger, trigger + window
    samples = [Sample(t) for t in sample_times] + (read_ratings(ratings) if ratings else [])
    say_if_slow_to_check(file, "before reading it")
    report = analyze_log(file, session=session, start=start, end=end, width=width, select=select,
                         samples=samples, visitor=visitor)
    if fmt == "json":
        out.print(json.dumps(report.to_dict(), indent=2), markup=False)
    elif fmt == "csv":
        out.print(_series_csv(report), markup=False, end="")
    else:
        out.print(_table(report))


def _series_csv(report: Report) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    names = list(report.series)
    writer.writerow(["time", *names])
    for i, t in enumerate(report.times):
        writer.writerow([f"{t:g}", *("" if v != v else f"{v:.6g}" for v in (report.series[n][i] for n in names))])
    return buf.getvalue()


def _table(report: Report) -> Table:
    d = report.to_dict()
    table = Table(title=f"session {report.session}: {report.start:g}..{report.end:g} s, "
                        f"{report.width:g} s bins, {report.nodes} nodes")
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_row("total activation (eq. 5.2)", _fmt(d["total"]))
    for name, v in d["clusters"].items():
        table.add_row(f"cluster {name} (eq. 5.4)", _fmt(v))
    for s in d["samples"]:
        for key, label in [("average", "5.5"), ("peak", "5.6"), ("proximal_average", "5.7"), ("proximal_peak", "5.8")]:
            if s[key] is not None:
                table.add_row(f"sample {s['time']:g} s {key.replace('_', ' ')} (eq. {label})", _fmt(s[key]))
    for metric, c in d["correlation"].items():
        table.add_row(f"Pearson r, {metric.replace('_', ' ')} vs rating (n={c['n']})", f"{_fmt(c['r'])} (p {_fmt(c['p'])})")
    lat, var = report.latency, report.variety
    table.add_row(f"response latency, median s ({lat.answered} of {lat.entries} cone entries)", _fmt(lat.median))
    table.add_row("response latency, p95 s", _fmt(lat.p95))
    table.add_row(f"action entropy, bits per 10 s window ({var.windows} windows)", _fmt(var.entropy))
    table.add_row("repetition rate", _fmt(var.repetition))
    return table


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.4f}"


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--kind", type=click.Choice(list(KINDS)), required=True,
              help="exemplars (Fig. 5.1), action (5.2), error (5.3), action-value (5.4, 5.6), activation (5.7, 5.8).")
@click.option("-o", "--output", "target", type=click.Path(dir_okay=False), required=True, callback=_image,
              help="Image to write: .png (also without an extension), .svg or .pdf.")
@click.option("--session", type=int, help="Session id (default: the newest).")
@click.option("--node", "nodes", multiple=True,
              help="Node for the per-node figures, repeat for stacked panels (default: the first CBLA node).")
def plot(file, kind, target, session, nodes):
    """Draw one of the thesis' figures from a logged run as a PNG (or SVG, PDF)."""
    say_if_slow_to_check(file, "before reading it")
    try:
        plot_log(file, kind, target, session=session, nodes=nodes)
    except OSError as exc:
        raise cannot_write(target, exc) from None
    err.print(f"wrote {target}", markup=False)


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--format", "fmt", type=click.Choice(["csv"]), default="csv", show_default=True)
@click.option("-o", "--output", "target", type=click.Path(dir_okay=False, writable=True), help="File (default: stdout).")
@click.option("--session", type=int, help="Only this session (default: all).")
def export(file, fmt, target, session):
    """Export the tick rows, one row per node tick."""
    say_if_slow_to_check(file, "before reading it")
    try:
        count = export_csv(file, sys.stdout if target is None else target, session=session)
    except BrokenPipeError:
        raise  # the reader of stdout has gone: the group stops quietly
    except OSError as exc:
        raise cannot_write(target, exc) from None
    err.print(f"exported {count} tick rows", markup=False)
