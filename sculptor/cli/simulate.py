"""`sculptor simulate`: compile a .sculpt file and run it on the simulated sculpture.

Thin: compiling, the scenario, the recorder and the run are library calls;
this module only turns options into arguments, shows progress on stderr
and prints the summary table on stdout.
"""

from __future__ import annotations

from pathlib import Path

import click
from rich.progress import BarColumn, Progress as Bar, TextColumn, TimeElapsedColumn
from rich.table import Table

from sculptor.cli import main
from sculptor.cli.console import err, out
from sculptor.cli.failures import compiled, refused_run
from sculptor.cli.options import links_option, profile_option, seed_option
from sculptor.cli.options import DURATION
from sculptor.cli.recording import check_log_options, log_options, open_log
from sculptor.cli.stopping import stopped_like_ctrl_c
from sculptor.contracts.switching import ENGINES
from sculptor.runtime.simulate import Progress, RunSummary, SpeedError, parse_speed, simulate as run_simulation


@main.command()
@click.argument("file", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--scenario", "-s", "scenario_name", metavar="S",
              help="Scenario file, or a scenario's name: beside FILE first, then the shipped ones.")
@click.option("--duration", type=DURATION, help="Simulated time, e.g. 900s, 15m (default: the scenario's, else 900 s).")
@click.option("--steps", type=click.IntRange(min=1), help="Run for N ticks of the slowest node instead.")
@seed_option
@links_option
@profile_option
@click.option("--engine", type=click.Choice(ENGINES), help="Start every node on this engine.")
@click.option("--speed", default="max", show_default=True, help="max, realtime or xN (N times real time).")
@log_options
def simulate(file, scenario_name, duration, steps, seed, links, profile, engine, speed, log, no_log, resume):
    """Run FILE on the simulated sculpture and print a summary."""
    from sculptor.backends.sim import SimBackend, load_scenario
    from sculptor.backends.sim.shipped import find_scenario

    check_log_options(log, no_log, resume)
    if duration is not None and steps is not None:
        raise click.UsageError("give --duration or --steps, not both")
    if duration is not None and not duration > 0:
        raise click.BadParameter("the simulated time must be longer than zero, e.g. 900s", param_hint="'--duration'")
    try:
        parse_speed(speed)
    except SpeedError as exc:
        raise click.BadParameter(str(exc), param_hint="'--speed'") from None
    scenario_file = find_scenario(scenario_name, file) if scenario_name is not None else None
    graph = compiled(file, links, profile).graph
    scenario = None
    if scenario_file is not None:
        scenario = load_scenario(scenario_file)
        scenario.validate_against(graph)
    recorder, learners = open_log(file, graph, seed=seed, backend="sim", scenario=scenario_name, log=log,
                                  no_log=no_log, resume=resume)
    with refused_run(file), stopped_like_ctrl_c() as stop:
        summary = _run(graph, SimBackend(scenario), scenario, duration, steps, seed, engine, speed, recorder, learners)
    _print_summary(summary, recorder)
    stop.end(summary.interrupted)


def _run(graph, backend, scenario, duration, steps, seed, engine, speed, recorder, learners) -> RunSummary:
    columns = (TextColumn("[bold]simulating"), BarColumn(), TextColumn("{task.fields[status]}"), TimeElapsedColumn())
    with Bar(*columns, console=err, transient=True) as bar:
        task = bar.add_task("run", total=None, status="starting")

        def progress(p: Progress) -> None:
            bar.update(task, total=p.duration, completed=p.time,
                       status=f"{p.time:,.0f}/{p.duration:,.0f} s  {p.ticks_per_second:,.0f} ticks/s  "
                              f"{p.active_nodes}/{p.nodes} nodes active")

        return run_simulation(graph, backend, scenario, duration=duration, steps=steps, seed=seed, engine=engine,
                              speed=speed, sink=recorder, learners=learners, progress=progress,
                              snapshot=None if recorder is None else recorder.snapshot_round)


def _print_summary(s: RunSummary, recorder) -> None:
    table = Table(title="simulation" + (" (interrupted)" if s.interrupted else ""), show_header=False)
    table.add_column("what", style="bold")
    table.add_column("value", justify="right")
    rows = [
        ("simulated time", f"{s.duration:,.1f} s"),
        ("wall time", f"{s.wall_time:,.2f} s"),
        ("real-time factor", f"{s.real_time_factor:,.0f}x"),
        ("node ticks", f"{s.node_ticks:,}"),
        ("ticks per second", f"{s.ticks_per_second:,.0f}"),
        ("nodes / boards", f"{s.nodes} / {s.boards}"),
        ("active at the end", f"{s.active_nodes}"),
        ("engines at the end", ", ".join(f"{k} {v}" for k, v in s.engines.items())),
        ("I/O cycle", f"{s.io_period * 1000:.1f} ms ({s.io_cycles:,} cycles)"),
        ("events", f"{s.events:,}"),
        ("overruns (missed deadlines)", f"{s.overruns:,}"),
        ("max lateness", f"{s.max_lateness * 1000:.1f} ms"),
        ("SMA clamps", f"{s.sma_limit_hits:,}"),
        ("seed", f"{s.seed}"),
    ]
    for row in rows:
        table.add_row(*row)
    out.print(table)
    if recorder is not None:
        out.print(f"log: {recorder.path} (session {recorder.session})", markup=False)
