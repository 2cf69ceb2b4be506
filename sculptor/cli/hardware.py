"""`sculptor devices`, `poke`, `sample` and `run`: the commands that touch real boards.

Thin: finding, checking and running boards are library calls in
sculptor.backends.teensy; this module turns options into arguments and
renders the results. A board problem is a :class:`HardwareError`, which the
group prints with its hint (exit 1), never a traceback.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click
from rich.console import Group
from rich.live import Live
from rich.table import Table
from rich.text import Text

from sculptor import devices as device_kinds
from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.discovery import BoardTarget, resolve_cli
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.layout import BoardLayout, board_layouts
from sculptor.contracts.switching import ENGINES
from sculptor.backends.teensy.live import LiveState, run_on_boards
from sculptor.backends.teensy.tools import BoardInfo, LayoutPlan, describe_layout, layout_for, list_boards, plan_layout
from sculptor.backends.teensy.tools import poke as poke_board
from sculptor.backends.teensy.tools import port_ranges, port_runs, read_layout, write_layout
from sculptor.backends.teensy.tools import sample as sample_board
from sculptor.backends.teensy.udev import udev_rules
from sculptor.cli import main
from sculptor.cli.console import err, out
from sculptor.cli.failures import compiled, refused_run
from sculptor.cli.options import DURATION, links_option, profile_option, seed_option
from sculptor.cli.recording import check_log_options, log_options, open_log
from sculptor.cli.stopping import stopped_like_ctrl_c
from sculptor.errors import UserError
from sculptor.graph import Graph
from sculptor.devices.board import PWM_PORTS
from sculptor.safety.ceilings import DEFAULT_CEILINGS

FILE = click.Path(exists=True, dir_okay=False, path_type=Path)


#: What to do about a port given to `devices --port` that does not answer.
PORT_HINT = ("give the port of a board that runs sculptor's firmware (ls /dev/ttyACM* /dev/sculptor-*) or a "
             "pyserial URL; a board in its bootloader shows up after flashing")


def _targets(graph: Graph) -> list[BoardTarget]:
    return [BoardTarget(b.name, b.serial, b.port) for b in graph.boards]


def _board(board: str, file: Path | None) -> tuple[BoardTarget, BoardLayout | None]:
    """BOARD as a declared board of FILE (with its layout), a port or a URL."""
    graph = compiled(file).graph if file is not None else None
    target = resolve_cli(board, _targets(graph) if graph else [])
    layout = board_layouts(graph).get(target.name) if graph else None
    return target, layout


# --- devices -------------------------------------------------------------------


def _ports_text(info: BoardInfo) -> str:
    if info.identity is None:
        return ""
    return ", ".join(
        (f"{a}-{b}" if a != b else f"{a}") + f" {kinds}" + (f" ({bits}-bit)" if bits else "")
        for a, b, kinds, bits in port_ranges(info.identity)
    )


def _counters_table(info: BoardInfo) -> Table:
    c = info.counters
    assert c is not None
    out.print(f"{info.port} counters: up {c.uptime_ms / 1000:,.0f} s, frames {c.frames_ok:,} ok / "
              f"{c.frames_bad:,} bad, host timeouts {c.host_timeouts:,}, output write faults {c.output_faults:,}",
              markup=False)
    table = Table()
    for column in ("port", "kind", "activations", "on time", "limit hits", "held for"):
        table.add_column(column, justify="left" if column == "kind" else "right")
    for a in c.actuators:
        table.add_row(str(a.port), p.KIND_NAMES[a.kind], f"{a.activations:,}", f"{a.on_ms / 1000:,.1f} s",
                      f"{a.limit_hits:,}", f"{a.hold_ms / 1000:.1f} s" if a.hold_ms else "")
    return table


LAYOUT_SOURCES = {
    p.LAYOUT_BUILD: "the firmware's build default",
    p.LAYOUT_STORED: "stored",
    p.LAYOUT_DAMAGED: "DAMAGED: the stored layout fails its check (a write was cut short), so every port is limited "
                      "until it is written again with `sculptor layout write`",
}


def _layout_text(layout: p.Layout) -> str:
    source = LAYOUT_SOURCES.get(layout.source, f"source {layout.source}")
    return f"layout ({source}): {describe_layout(layout)}"


@main.command()
@click.option("--udev", "udev_file", type=FILE, metavar="FILE.sculpt",
              help="Print udev rules giving each board declared in FILE a stable name, instead of listing.")
@click.option("--port", "ports", multiple=True, metavar="PORT",
              help="Also ask this port or pyserial URL (repeatable), e.g. the pty of a host-built firmware.")
def devices(udev_file: Path | None, ports: tuple[str, ...]) -> None:
    """List the boards found: port, serial number, firmware, port map, maintenance counters.

    A --port that does not answer is an error (exit 1), said after the list of those that did.
    """
    if udev_file is not None:
        out.print(udev_rules(_targets(compiled(udev_file).graph)), markup=False, end="")
        return
    found = list_boards(ports)
    usb, asked = found[:len(found) - len(ports)], found[len(found) - len(ports):]  # list_boards' order
    silent = [info for info in asked if info.identity is None]
    listed = usb + [info for info in asked if info.identity is not None]
    if listed:
        _list(listed)
    if silent:
        raise UserError("\n".join(info.problem if info.port in info.problem else f"{info.port}: {info.problem}"
                                   for info in silent), PORT_HINT)
    if not listed:
        raise UserError("no Teensy boards found (USB VID:PID 16C0:0483)",
                        "check the USB cable; a board in its bootloader shows up after flashing; "
                        "pass --port for a board on another kind of port")


def _list(found: list[BoardInfo]) -> None:
    """The boards found as a table, then each one's port map, layout and counters."""
    table = Table()
    for column in ("port", "serial", "board id", "firmware", "protocol", "state"):
        table.add_column(column)
    for info in found:
        ident = info.identity
        table.add_row(
            info.port,
            info.serial or "",
            ident.board_id if ident else "",
            ".".join(map(str, ident.firmware)) if ident else "",
            str(ident.protocol_version) if ident else "",
            info.problem or "ok",
        )
    out.print(table)
    for info in found:
        if info.identity is not None:
            out.print(f"{info.port} ports: {_ports_text(info)}", markup=False)
        if info.layout is not None:
            out.print(f"{info.port} {_layout_text(info.layout)}", markup=False)
        if info.counters is not None:
            out.print(_counters_table(info))


# --- poke and sample ---------------------------------------------------------------


@main.command()
@click.argument("board")
@click.argument("channel")
@click.argument("value", type=click.FloatRange(0.0, 1.0))
@click.option("--file", "-f", "file", type=FILE, help="The .sculpt file declaring BOARD and CHANNEL.")
@click.option("--kind", type=click.Choice(device_kinds.names("output")),
              help="Device kind on CHANNEL when no --file declares it (so the board applies its limits).")
@click.option("--hold", type=DURATION, default="1 s", show_default=True, help="How long to drive it, e.g. 2s.")
def poke(board: str, channel: str, value: float, file: Path | None, kind: str | None, hold: float) -> None:
    """Drive one output CHANNEL of BOARD at VALUE (0..1) for a while, then every output safe.

    BOARD is a board declared in --file, a port or a pyserial URL. CHANNEL is
    a declared channel name, or without --file a pin label (pwm0, pca:3, port:5).
    """
    target, layout = _board(board, file)
    result = poke_board(target, channel, value, layout=layout, kind=kind, hold=hold)
    out.print(
        f"{result.board} {result.channel} (port {result.port}, {result.kind}) at {result.level:.3f} "
        f"(value {result.value}) for {result.seconds:g} s" + ("; the board limited it" if result.limited else ""),
        markup=False,
    )
    if result.limited and result.hold_ms:
        err.print(f"note: port {result.port} was still cooling down or held after a reset for "
                  f"{result.hold_ms / 1000:.1f} s when the poke began", markup=False)
    if result.limited and result.port_limited and device_kinds.kind(result.kind).board_kind != "sma":
        err.print(f"note: the board's layout limits port {result.port} like an SMA wire; if no wire is on it, "
                  "mark it free: sculptor layout write BOARD --free PORTS (or -f FILE.sculpt)", markup=False)


@main.command()
@click.argument("board")
@click.option("--file", "-f", "file", type=FILE, help="The .sculpt file declaring BOARD.")
@click.option("--count", "-n", type=click.IntRange(min=1), default=10, show_default=True, help="Samples to take.")
@click.option("--interval", type=DURATION, default="100 ms", show_default=True, help="Time between samples, e.g. 100ms.")
def sample(board: str, file: Path | None, count: int, interval: float) -> None:
    """Read every input of BOARD (tab-separated: time, then one column per channel).

    IR and light sensors read 12-bit counts, accelerometer axes g. Without
    --file every input port of the board is read.
    """
    target, layout = _board(board, file)
    channels, rows = sample_board(target, layout=layout, count=count, interval=interval)
    # click.echo, not rich: the tabs must reach a pipe or a spreadsheet unexpanded
    click.echo("\t".join(("t", *channels)))
    for t, values in rows:
        click.echo("\t".join((f"{t:.3f}", *(f"{v:g}" for v in values))))


# --- layout ------------------------------------------------------------------------


@main.group()
def layout() -> None:
    """Show or write a board's own layout: which ports are free of SMA limits, and its ceilings."""


@layout.command("show")
@click.argument("board")
@click.option("--file", "-f", "file", type=FILE, help="The .sculpt file declaring BOARD.")
def layout_show(board: str, file: Path | None) -> None:
    """Print the layout stored on BOARD (a declared board, a port or a pyserial URL)."""
    target, _ = _board(board, file)
    found = read_layout(target)
    out.print(f"{target.name} {_layout_text(found)}", markup=False)


def _port_list(text: str) -> int:
    """A port list such as 0-7,12 as a bit mask."""
    mask = 0
    for part in filter(None, (t.strip() for t in text.split(","))):
        first, _, last = part.partition("-")
        if not first.isdigit() or (last and not last.isdigit()):
            raise click.BadParameter(f"{part!r} is not a port or a range of ports such as 0-7", param_hint="--free")
        lo, hi = int(first), int(last or first)
        if not 0 <= lo <= hi < PWM_PORTS:
            raise click.BadParameter(f"{part!r}: output ports are 0-{PWM_PORTS - 1}", param_hint="--free")
        mask |= ((1 << (hi - lo + 1)) - 1) << lo
    return mask


@layout.command("write")
@click.argument("boards", nargs=-1)
@click.option("--file", "-f", "file", type=FILE, help="Write each declared board's layout (default: every board of FILE).")
@click.option("--free", "free", metavar="PORTS", help="Without --file: the output ports that carry no SMA wire, e.g. 0-7,12.")
@click.option("--default", "erase", is_flag=True, help="Erase the stored layout: the board uses its build default again.")
@click.option("--yes", "-y", is_flag=True, help="Do not ask before freeing ports of SMA limits (needed without a terminal).")
def layout_write(boards: tuple[str, ...], file: Path | None, free: str | None, erase: bool, yes: bool) -> None:
    """Store a layout on BOARDS: from --file (its SMA wires' ports limited, its other outputs free,
    the board's declared ceilings), from --free, or --default.

    Every port a layout does not mark free is limited like an SMA wire. A port
    that becomes limited is held off as after a reset (docs/hardware.md). A
    port that becomes free is driven without any limit, so the ports a write
    frees are listed (with the file's device on each) and it asks first.
    """
    if sum(x is not None and x is not False for x in (file, free, erase or None)) != 1:
        raise click.UsageError("give exactly one of --file, --free and --default")
    if file is not None:
        graph = compiled(file).graph
        layouts = board_layouts(graph)
        targets = [resolve_cli(b, _targets(graph)) for b in boards] or _targets(graph)
        plans = [plan_layout(t, layout_for(layouts[t.name]), layouts[t.name]) for t in targets]
    else:
        if not boards:
            raise click.UsageError("name the board (a port or pyserial URL) to write")
        mask = 0 if erase else _port_list(free or "")
        d = DEFAULT_CEILINGS
        message = p.LayoutSet(1 if erase else 0, mask, d.max_on_ms, d.min_cool_ms, d.duty_permille, d.window_ms)
        plans = [plan_layout(resolve_cli(b), message) for b in boards]
    risky = [plan for plan in plans if plan.needs_confirmation]
    for plan in risky:
        err.print(_freed_text(plan), markup=False)
    if risky and not yes:
        if not _can_ask():
            raise HardwareError("layout write would free ports of SMA limits, and there is no terminal to ask on",
                                "check that no SMA wire is on the ports listed, then pass --yes")
        click.confirm("A wire on a free port is driven without any limit. Write?", abort=True, err=True)
    for plan in plans:
        found = write_layout(plan.target, plan.message)
        out.print(f"{plan.target.name} {_layout_text(found)}", markup=False)


def _freed_text(plan: LayoutPlan) -> str:
    """The ports a write frees of SMA limits (or what erasing the stored layout does), for the user to check."""
    name = plan.target.name
    if plan.message.op == 1:
        return (f"{name}: erasing its stored layout gives it the firmware's build default, which may free ports "
                "of SMA limits (-DSCULPTOR_FREE_PORTS; the board reports them once it is back)")
    by_what: dict[str, list[int]] = {}
    for port, what in plan.freed:
        by_what.setdefault(what, []).append(port)
    ports = "; ".join(f"{'ports' if len(on) > 1 else 'port'} {port_runs(on)}: {what}" for what, on in by_what.items())
    return f"{name}: frees of SMA limits (limited now) {ports}"


def _can_ask() -> bool:
    """Whether a person can answer a question: stdin is a terminal."""
    return sys.stdin.isatty()


# --- run ---------------------------------------------------------------------------


def _live_view(state: LiveState) -> Group:
    head = (f"t {state.time:,.1f} s" + (f" / {state.duration:,.0f} s" if state.duration else "")
            + f"   lateness mean {state.mean_lateness_ms:.2f} ms, max {state.max_lateness_ms:.1f} ms"
            + f"   overruns {state.overruns}   events {state.events}")
    boards = Table(title="boards", title_justify="left")
    for column in ("board", "link", "exchanges", "misses", "bad frames", "losses", "rtt p50", "rtt p99",
                   "last problem"):
        boards.add_column(column)
    for b in state.boards:
        link = Text("STALE", style="red") if b.stale or not b.connected else Text("ok", style="green")
        boards.add_row(b.name, link, f"{b.exchanges:,}", f"{b.misses:,}", f"{b.rejected:,}", f"{b.losses:,}",
                       f"{b.rtt_p50_ms:.2f} ms", f"{b.rtt_p99_ms:.2f} ms", b.last_error)
    nodes = Table(title="nodes", title_justify="left")
    for column in ("node", "engine", "output", "", "idle", "ticks"):
        nodes.add_column(column)
    for n in state.nodes:
        bar = "#" * round(n.output * 20)
        nodes.add_row(n.name, n.engine, f"{n.output:.2f}", f"{bar:<20}", "idle" if n.idle else "", f"{n.ticks:,}")
    return Group(head, *(f"warning: {w}" for w in state.warnings), boards, nodes)


@main.command()
@click.argument("file", type=FILE)
@links_option
@profile_option
@seed_option
@click.option("--duration", type=DURATION, help="How long to run, e.g. 15m (default: until Ctrl-C).")
@click.option("--engine", type=click.Choice(ENGINES), help="Start every node on this engine.")
@log_options
@click.option("--live/--no-live", default=True, show_default=True, help="Show the live view on stderr.")
def run(file: Path, links, profile, seed: int, duration, engine, log: Path | None, no_log: bool,
        resume: Path | None, live: bool) -> None:
    """Run FILE in real time on its boards; Ctrl-C (SIGTERM, SIGHUP) sets every output safe and stops."""
    from sculptor.backends.teensy.backend import TeensyBackend

    check_log_options(log, no_log, resume)
    graph = compiled(file, links, profile).graph
    recorder, learners = open_log(file, graph, seed=seed, backend="teensy", log=log, no_log=no_log, resume=resume)
    with refused_run(file), stopped_like_ctrl_c() as stop:
        summary = _run(graph, TeensyBackend(), duration, seed, engine, recorder, learners, live)
    _print_summary(summary, recorder)
    stop.end(summary.interrupted)


def _run(graph, backend, duration, seed, engine, recorder, learners, live: bool):
    """The run, recorded with engine snapshots when there is a recorder, the live view on stderr if asked."""
    options = dict(duration=duration, seed=seed, engine=engine, sink=recorder, learners=learners,
                   snapshot=None if recorder is None else recorder.snapshot_round)
    if not live:
        seen: set[str] = set()

        def warn(state: LiveState) -> None:
            for warning in set(state.warnings) - seen:
                err.print(f"warning: {warning}", markup=False)
                seen.add(warning)

        return run_on_boards(graph, backend, update=warn, **options)
    with Live(console=err, auto_refresh=False, transient=False) as view:
        return run_on_boards(graph, backend, update=lambda s: view.update(_live_view(s), refresh=True), **options)


def _print_summary(summary, recorder) -> None:
    """The summary table on stdout."""
    table = Table(title="run" + (" (interrupted: outputs set safe)" if summary.interrupted else ""), show_header=False)
    for what, value in (
        ("run time", f"{summary.duration:,.1f} s"),
        ("node ticks", f"{summary.node_ticks:,}"),
        ("I/O cycles", f"{summary.io_cycles:,} of {summary.io_period * 1000:.1f} ms"),
        ("nodes / boards", f"{summary.nodes} / {summary.boards}"),
        ("engines at the end", ", ".join(f"{k} {v}" for k, v in summary.engines.items())),
        ("overruns", f"{summary.overruns:,}"),
        ("max lateness", f"{summary.max_lateness * 1000:.1f} ms"),
        ("events", f"{summary.events:,}"),
    ) + ((("log", f"{recorder.path} (session {recorder.session})"),) if recorder is not None else ()):
        table.add_row(what, value)
    out.print(table)
