"""The runtime's Backend for real boards: one serial round trip per board per I/O cycle.

Levels 0..1 from the runtime become the protocol's 12-bit values; raw words
come back as 12-bit counts or g (docs/protocol.md). Outputs are clamped and a
non-finite level is sent as the safe state, so a bug upstream cannot send
nonsense to an actuator: the host's own depth of the safety limits, beside
the compiler's and the firmware's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.discovery import BoardTarget, PortInfo, resolve
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.layout import BoardLayout, board_layouts
from sculptor.backends.teensy.link import SETUP_TIMEOUT, BoardLink, FrameLink, check_version, configure, identify
from sculptor.backends.teensy.port import open_port
from sculptor.backends.teensy.session import BoardSession, LinkError, LinkHealth, LinkOptions
from sculptor.backends.teensy.wiring import Wiring, check_layout, check_ports, plan
from sculptor.graph import Board, Graph
from sculptor.contracts.backend import BoardReading


def level_to_wire(level: float) -> int:
    """A 0..1 level as a WRITE value; NaN or infinity become the safe state 0."""
    return p.level_to_value(level) if math.isfinite(level) else 0


def connect(
    board: Board,
    wiring: Wiring | Callable[[p.Identify], Wiring],
    options: LinkOptions,
    ports: Sequence[PortInfo] | None = None,
) -> BoardLink:
    """Find, open, identify, version-check and configure one board: a new session.

    ``wiring`` may be a function of the board's identity, for wiring checks
    that configure whatever ports the board has. The board's own layout is
    read and checked against the wiring before anything is configured.

    Raises :class:`HardwareError` for what a user must fix (missing board,
    busy port, wrong firmware, pins the board lacks, a layout that contradicts
    the wiring) and :class:`~sculptor.backends.teensy.session.LinkError` for
    link trouble.
    """
    target = resolve(BoardTarget(board.name, board.serial, board.port), ports)
    port = open_port(board.name, target, timeout=min(0.01, options.reply_timeout))
    try:
        frames = FrameLink(board.name, port, options.reply_timeout)
        port.reset_input_buffer()
        identity = identify(frames)
        check_version(board.name, target, identity)
        if callable(wiring):
            wiring = wiring(identity)
        check_ports(board.name, wiring, identity)
        layout = frames.request(p.LayoutRequest(), p.Layout, max(frames.timeout, SETUP_TIMEOUT))
        warnings = check_layout(board.name, wiring, layout)
        configure(frames, wiring, identity)
        return BoardLink(frames, identity, wiring, layout, warnings)
    except LinkError as exc:
        port.close()
        raise HardwareError(
            f"board {board.name} at {target} does not answer: {exc}",
            "is it running the sculptor firmware (docs/firmware.md)? `sculptor devices` lists what answers",
        ) from None
    except BaseException:
        port.close()
        raise


def _same_board(connect_once: Callable[[], BoardLink]) -> Callable[[], BoardLink]:
    """A connector that refuses, on reconnection, a board answering with another id than at first."""
    first: list[str] = []

    def connect_again() -> BoardLink:
        link = connect_once()
        found = link.identity.board_id
        if first and found != first[0]:
            link.close()
            raise HardwareError(
                f"board {link.frames.board} now answers as {found!r}, not {first[0]!r} as when the run started",
                "another board was plugged in its place; put the right one back",
            )
        first[:] = [found]
        return link

    return connect_again


@dataclass
class _Board:
    layout: BoardLayout
    wiring: Wiring
    session: BoardSession
    levels: list[int]


class TeensyBackend:
    """Every declared board of a graph, each over its own serial link.

    Parameters
    ----------
    options : LinkOptions
        Timeouts, heartbeat interval and reconnection backoff.
    host_timeout_ms : int
        Host silence after which each board puts its outputs in the safe state.
    ports : sequence of PortInfo, optional
        The USB ports to search by serial number (default: ask the system).
    """

    def __init__(
        self, options: LinkOptions = LinkOptions(), host_timeout_ms: int = 200, ports: Sequence[PortInfo] | None = None
    ) -> None:
        self.options = options
        self.host_timeout_ms = host_timeout_ms
        self._ports = ports
        self._boards: dict[str, _Board] = {}

    def start(self, graph: Graph, seed: int = 0) -> None:
        """Connect every board (``seed`` is unused: hardware is not reproducible)."""
        if not graph.boards:
            raise HardwareError(
                f"sculpture {graph.sculpture!r} declares no boards to run on",
                "declare one (board teensy { serial = \"...\" }) or use `sculptor simulate`",
            )
        layouts = board_layouts(graph)
        boards = []
        for board in graph.boards:
            if board.protocol != p.PROTOCOL_VERSION:
                raise HardwareError(
                    f"board {board.name} is declared with protocol {board.protocol}; "
                    f"this sculptor speaks protocol {p.PROTOCOL_VERSION}",
                    f"set `protocol = {p.PROTOCOL_VERSION}` and flash the firmware of this sculptor version",
                )
            layout = layouts[board.name]
            wiring = plan(layout, self.host_timeout_ms)
            session = BoardSession(
                board.name,
                _same_board(lambda b=board, w=wiring: connect(b, w, self.options, self._ports)),
                wiring.safe_levels,
                len(wiring.inputs),
                self.options,
            )
            boards.append(_Board(layout, wiring, session, list(wiring.safe_levels)))
        try:
            for b in boards:
                b.session.start()
                self._boards[b.layout.board.name] = b
        except BaseException:
            for b in boards:  # the boards already connected go safe at once, not after their timeout
                b.session.safe_state()
                b.session.close()
            self._boards.clear()
            raise

    def exchange(self, board: str, outputs: Mapping[str, float], t: float) -> BoardReading:
        """Write ``board``'s outputs (missing channels keep their level), read all its inputs."""
        b = self._boards[board]
        for i, channel in enumerate(b.wiring.outputs):
            if channel in outputs:
                b.levels[i] = level_to_wire(outputs[channel])
        values, stale, events = b.session.exchange(b.levels, t)
        return BoardReading(dict(zip(b.wiring.inputs, values)), stale, events)

    def safe_state(self) -> None:
        """Every output of every board to 0 now; a board that is gone is safe by its own timeout."""
        for b in self._boards.values():
            b.levels = list(b.wiring.safe_levels)
            b.session.safe_state()

    def close(self) -> None:
        for b in self._boards.values():
            b.session.close()
        self._boards.clear()

    def warnings(self) -> list[str]:
        """What the boards' layouts mean for the sculpture (outputs limited like SMA wires), once started."""
        return [w for b in self._boards.values() for w in b.session.warnings]

    def health(self) -> dict[str, LinkHealth]:
        """Link health per board, for a live view."""
        return {name: b.session.health for name, b in self._boards.items()}

    @property
    def boards(self) -> tuple[str, ...]:
        return tuple(self._boards)
