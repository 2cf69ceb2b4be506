"""Wiring checks and inventory: what `sculptor devices`, `poke` and `sample` do.

Each function returns plain data; the CLI renders it. A board is named by a
:class:`BoardTarget` (declared in a `.sculpt` file, or just a port or URL).
Outside a declared sculpture, channels are named by pin label (``3``,
``pca:2``, ``A0``, ``port:36``) and the device kind must be given, so the
firmware knows which safety limits apply.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from sculptor import devices
from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.backend import connect, level_to_wire
from sculptor.backends.teensy.discovery import FIND_HINT, BoardTarget, PortInfo, resolve, teensy_ports
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.layout import BoardLayout, Slot
from sculptor.backends.teensy.link import BoardLink, BoardRefused, FrameLink, check_version, identify
from sculptor.backends.teensy.port import open_port
from sculptor.backends.teensy.session import LinkError, LinkOptions, LinkTimeout
from sculptor.backends.teensy.wiring import Wiring, board_layout, kind_code, plan, port_of
from sculptor.errors import USAGE
from sculptor.devices.board import PWM_PORTS
from sculptor.graph import Board
from sculptor.safety.ceilings import DEFAULT_CEILINGS, Ceilings



@dataclass(frozen=True)
class BoardInfo:
    """One board found: where it is and what it says about itself."""

    port: str
    serial: str | None
    identity: p.Identify | None
    counters: p.Counters | None
    problem: str = ""  # why identity is missing (busy, silent, not sculptor firmware ...)
    layout: p.Layout | None = None


@dataclass(frozen=True)
class PokeResult:
    """What a poke drove and what the board reported meanwhile."""

    board: str
    channel: str
    port: int
    kind: str
    level: float
    value: int
    seconds: float
    limited: bool
    port_limited: bool = False  # the board's layout limits this port like an SMA wire
    hold_ms: int = 0  # the port's cool-down left when the poke began


def _exchange(link: BoardLink, levels: Sequence[int], attempts: int = 3) -> tuple[list[float], frozenset[str]]:
    """One exchange, retried over a lost reply or two; a dead link is a HardwareError."""
    for _ in range(attempts):
        try:
            return link.exchange(levels)
        except LinkTimeout:
            continue
        except LinkError as exc:
            raise HardwareError(str(exc), FIND_HINT) from None
    raise HardwareError(f"board {link.frames.board} stopped answering ({attempts} replies missed)", FIND_HINT)


def _board(target: BoardTarget, ceilings: Ceilings = DEFAULT_CEILINGS) -> Board:
    return Board(target.name, None, "teensy3", target.serial, target.port, p.PROTOCOL_VERSION, None, ceilings)


def _identified(name: str, target: str, timeout: float) -> tuple[FrameLink, p.Identify]:
    """An open link that has identified the board (no session: nothing is driven); closed again on failure."""
    port = open_port(name, target, timeout=0.01)
    try:
        frames = FrameLink(name, port, timeout)
        port.reset_input_buffer()
        return frames, identify(frames)
    except BaseException:
        port.close()
        raise


def inspect(target: str, name: str | None = None, serial: str | None = None, timeout: float = 0.1) -> BoardInfo:
    """Identify the board at ``target`` and read its maintenance counters and layout."""
    try:
        frames, identity = _identified(name or target, target, timeout)
    except HardwareError as exc:
        return BoardInfo(target, serial, None, None, exc.message)
    except LinkError as exc:
        return BoardInfo(target, serial, None, None, f"no sculptor firmware answered ({exc})")
    try:
        if identity.protocol_version != p.PROTOCOL_VERSION:
            return BoardInfo(target, serial, identity, None, f"protocol version {identity.protocol_version}: reflash")
        counters = frames.request(p.CountersRequest(), p.Counters)
        return BoardInfo(target, serial, identity, counters, layout=frames.request(p.LayoutRequest(), p.Layout))
    except LinkError as exc:
        return BoardInfo(target, serial, identity, None, f"stopped answering ({exc})")
    finally:
        frames.close()


def list_boards(extra: Sequence[str] = (), ports: Sequence[PortInfo] | None = None) -> list[BoardInfo]:
    """Every Teensy on USB (VID:PID 16C0:0483), then each port or URL in ``extra``."""
    found = [inspect(pi.device, serial=pi.serial) for pi in teensy_ports(ports)]
    return found + [inspect(target) for target in extra]


def port_ranges(identity: p.Identify) -> list[tuple[int, int, str, int]]:
    """The port map folded into runs: (first, last, kinds, bits) of equal ports."""
    runs: list[tuple[int, int, str, int]] = []
    for i, info in enumerate(identity.ports):
        kinds = "/".join(n for k, n in enumerate(p.KIND_NAMES) if k and info.supports(k)) or "none"
        if runs and runs[-1][1] == i - 1 and runs[-1][2:] == (kinds, info.bits):
            runs[-1] = (runs[-1][0], i, kinds, info.bits)
        else:
            runs.append((i, i, kinds, info.bits))
    return runs


def _single_output(target: BoardTarget, channel: str, kind: str) -> BoardLayout:
    """A layout of one output named by its pin label, for a board without a `.sculpt` file."""
    return BoardLayout(_board(target), (Slot(channel, channel, kind, channel, None),), ())


def poke(
    target: BoardTarget,
    channel: str,
    level: float,
    *,
    layout: BoardLayout | None = None,
    kind: str | None = None,
    hold: float = 1.0,
    period: float = 0.02,
    options: LinkOptions = LinkOptions(),
) -> PokeResult:
    """Drive one output at ``level`` (0..1) for ``hold`` seconds, then every output safe.

    With a declared ``layout`` the whole board is configured as declared
    (so SMA limits are the declared ones) and ``channel`` is a channel name;
    without, ``channel`` is a pin label and ``kind`` its device kind.
    """
    if not 0.0 <= level <= 1.0:
        raise HardwareError(f"level {level} for {channel} is outside 0..1", "give a level such as 0.5 (half power)")
    if layout is None:
        if kind not in devices.names("output"):
            raise HardwareError(
                f"poke {channel} on {target.name}: the device kind is needed outside a .sculpt file",
                f"pass --kind with one of {', '.join(devices.names('output'))}", exit_code=USAGE,
            )
        layout = _single_output(target, channel, kind)
    slots = {s.channel: s for s in layout.outputs}
    if channel not in slots:
        raise HardwareError(
            f"board {target.name} has no output channel {channel!r}",
            f"its outputs: {', '.join(slots) or 'none'}", exit_code=USAGE,
        )
    wiring = plan(layout)
    index = wiring.outputs.index(channel)
    port = port_of(slots[channel])  # a port: plan() refused a pin that names none
    link = connect(layout.board, wiring, options)
    levels = list(wiring.safe_levels)
    levels[index] = level_to_wire(level)
    limited = False
    start = time.monotonic()
    try:
        counters = link.frames.request(p.CountersRequest(), p.Counters)
        held_ms = next((a.hold_ms for a in counters.actuators if a.port == port), 0)
        while time.monotonic() - start < hold:
            _, notes = _exchange(link, levels)
            limited |= "limited" in notes
            time.sleep(period)
    finally:
        try:
            link.exchange(list(wiring.safe_levels))
        except LinkError:
            pass  # the board's own host timeout makes it safe
        link.close()
    port_limited = link.layout is not None and not link.layout.free(port)
    return PokeResult(target.name, channel, port, slots[channel].kind, level, levels[index], hold, limited,
                      port_limited, held_ms)


def _all_inputs(target: BoardTarget) -> Callable[[p.Identify], Wiring]:
    """A wiring factory: every input port the board offers, with its first input kind."""

    def make(identity: p.Identify) -> Wiring:
        slots = []
        for port, info in enumerate(identity.ports):
            kind = next((k for k in devices.names("input") if info.supports(kind_code(k))), None)
            if kind is None:
                continue
            axes = devices.kind(kind).axes or (None,)
            slots += [Slot(f"port{port}" + (f".{a}" if a else ""), f"port{port}", kind, f"port:{port}", None, a)
                      for a in axes]
        return plan(BoardLayout(_board(target), (), tuple(slots)))

    return make


def sample(
    target: BoardTarget,
    *,
    layout: BoardLayout | None = None,
    count: int = 10,
    interval: float = 0.1,
    options: LinkOptions = LinkOptions(),
) -> tuple[tuple[str, ...], list[tuple[float, list[float]]]]:
    """Read every input ``count`` times, ``interval`` seconds apart, outputs held safe.

    Returns the channel names and (seconds since start, readings) rows;
    without a declared ``layout`` every input port of the board is read.
    """
    if count < 1:
        raise HardwareError(f"sample count {count} must be at least 1", "pass --count 10, for example")
    wiring = plan(layout) if layout is not None else _all_inputs(target)
    board = layout.board if layout is not None else _board(target)
    link = connect(board, wiring, options)
    rows = []
    start = time.monotonic()
    try:
        for i in range(count):
            values, _ = _exchange(link, link.wiring.safe_levels)
            rows.append((time.monotonic() - start, values))
            if i < count - 1:
                time.sleep(interval)
    finally:
        link.close()
    return link.wiring.inputs, rows


def _maintenance(target: BoardTarget, options: LinkOptions) -> tuple[FrameLink, p.Identify]:
    """An identified, version-checked link for maintenance requests (no session: nothing is driven)."""
    where = resolve(target)
    try:
        frames, identity = _identified(target.name, where, max(options.reply_timeout, 0.1))
    except LinkError as exc:
        raise HardwareError(f"board {target.name} does not answer: {exc}", FIND_HINT) from None
    try:
        check_version(target.name, where, identity)
    except BaseException:
        frames.close()
        raise
    return frames, identity


def read_layout(target: BoardTarget, options: LinkOptions = LinkOptions()) -> p.Layout:
    """The board's layout: its free ports and its SMA ceilings, and whether it is stored, the build's or damaged."""
    frames, _ = _maintenance(target, options)
    try:
        return frames.request(p.LayoutRequest(), p.Layout)
    except LinkError as exc:
        raise HardwareError(f"board {target.name} does not answer: {exc}", FIND_HINT) from None
    finally:
        frames.close()


def write_layout(target: BoardTarget, layout: p.LayoutSet, options: LinkOptions = LinkOptions()) -> p.Layout:
    """Store ``layout`` on the board (``op`` 1: erase the stored one); returns the layout the board now has.

    The link identifies the board and sends the challenge it got, as the
    board requires. A port that becomes limited is held off as after a
    reset. Refused while another host drives the board, and when the
    ceilings are outside the firmware's bounds.
    """
    problems = Ceilings(layout.max_on_ms, layout.min_cool_ms, layout.duty_permille, layout.window_ms).problems()
    if layout.op == 0 and problems:
        raise HardwareError(f"layout for board {target.name}: {'; '.join(problems)}",
                            "give ceilings within the firmware's bounds (docs/firmware.md, \"SMA limits\")")
    frames, identity = _maintenance(target, options)
    try:
        return frames.request(dataclasses.replace(layout, challenge=identity.challenge), p.Layout, 0.5)
    except BoardRefused as exc:
        if exc.error.code == p.ERR_SESSION_RUNNING:
            raise HardwareError(f"board {target.name} is driving a show: its layout cannot change under it",
                                "stop the `sculptor run` using it (or wait for its host timeout), then write again") from None
        if exc.error.code == p.ERR_BAD_CHALLENGE:
            raise HardwareError(f"board {target.name} refused the layout: another program identified it in between",
                                "make sure no other program uses the board, then write again") from None
        raise HardwareError(f"board {target.name} refused the layout: {exc.error.describe()}",
                            "check the ceilings against docs/firmware.md, \"SMA limits\"") from None
    except LinkError as exc:
        raise HardwareError(f"board {target.name} does not answer: {exc}", FIND_HINT) from None
    finally:
        frames.close()


@dataclass(frozen=True)
class LayoutPlan:
    """What writing a layout to one board would change, before it is written."""

    target: BoardTarget
    message: p.LayoutSet
    current: p.Layout
    freed: tuple[tuple[int, str], ...]  # (port, what the file has there): limited now, free of SMA limits after

    @property
    def needs_confirmation(self) -> bool:
        """True when the write frees a port the board limits now (or gives up a stored layout for the build's,
        whose free ports the board does not report): a wrong file would leave a wire there unlimited."""
        return bool(self.freed) or (self.message.op == 1 and self.current.source != p.LAYOUT_BUILD)


def plan_layout(target: BoardTarget, message: p.LayoutSet, layout: BoardLayout | None = None,
                options: LinkOptions = LinkOptions()) -> LayoutPlan:
    """Read the board's layout and list the ports ``message`` frees that the board limits now.

    With the declared ``layout`` each such port is named by the file's device on it.
    """
    current = read_layout(target, options)
    on_port = {port_of(s): f"{s.device} ({s.kind})" for s in layout.outputs} if layout is not None else {}
    unknown = "nothing declared there" if layout is not None else "no file says what is wired there"
    freed = () if message.op == 1 else tuple(
        (port, on_port.get(port, unknown)) for port in range(PWM_PORTS)
        if message.free_mask >> port & 1 and not current.free(port))
    return LayoutPlan(target, message, current, freed)


def layout_for(layout: BoardLayout) -> p.LayoutSet:
    """The layout a declared board needs: its SMA wires' ports limited, its other outputs free, its ceilings."""
    return board_layout(plan(layout), layout.board.ceilings)


def describe_layout(layout: p.Layout | p.LayoutSet, outputs: int = PWM_PORTS) -> str:
    """One line: which ports are free, which limited, and the ceilings."""
    free = [i for i in range(outputs) if layout.free_mask >> i & 1]
    limited = [i for i in range(outputs) if not layout.free_mask >> i & 1]
    c = Ceilings(layout.max_on_ms, layout.min_cool_ms, layout.duty_permille, layout.window_ms)
    return (f"free ports {port_runs(free) or 'none'}; limited ports {port_runs(limited) or 'none'}: at most "
            f"{c.max_on_ms / 1000:g} s at full power, {c.min_cool_ms / 1000:g} s cool-down per "
            f"{c.max_on_ms / 1000:g} s on, {c.duty_permille / 10:g} % duty over {c.window_ms / 1000:g} s, "
            f"held {c.boot_hold_ms / 1000:g} s after a reset")


def port_runs(ports: list[int]) -> str:
    """Ports as runs: 0-7, 12."""
    out: list[list[int]] = []
    for port in ports:
        if out and out[-1][1] == port - 1:
            out[-1][1] = port
        else:
            out.append([port, port])
    return ", ".join(f"{a}-{b}" if a != b else f"{a}" for a, b in out)
