"""Host-built boards for the hardware tests: the firmware harness, and graphs that wire to it.

A board starts with the layout its graph needs (the free ports
`sculptor layout write` would give it) and as a board idle for longer than
its hold after a reset, so a test drives it at once.
"""

from __future__ import annotations

from pathlib import Path

from sculptor.backends.teensy.layout import board_layouts
from sculptor.backends.teensy.tools import layout_for
from sculptor.graph import BOARD_PROTOCOL
from tests.firmware.harness import BUILD, HostFirmware, build

REPO = Path(__file__).resolve().parents[2]


def firmware_binary() -> Path:
    """``make host`` (once per session, under the harness's lock); returns the binary."""
    return build("host") / "host" / "sculptor-fw"


def free_ports(graph, board: str) -> tuple[int, ...]:
    """The output ports of ``board`` that carry no SMA wire in ``graph``: what its layout makes free."""
    mask = layout_for(board_layouts(graph)[board]).free_mask
    return tuple(port for port in range(24) if mask >> port & 1)


def start_board(binary: Path, board_id: str = "b0", graph=None, board: str | None = None, **options) -> HostFirmware:
    """A board whose build layout frees the ports that ``graph`` (default: :func:`board_graph`) drives without SMA."""
    graph = graph if graph is not None else board_graph("unused", board_id)
    return HostFirmware(binary, board_id=board_id, free=free_ports(graph, board or graph.boards[0].name), **options)


def board_graph(pty: str, name: str = "b0", protocol: int = BOARD_PROTOCOL):
    """A one-board graph with one of each device kind, wired to the Control Module pins."""
    from sculptor.graph import Board, Channel, Device, Graph, SmaLimits

    def dev(dname, kind, pin, rng, units, sma=None, axes=False):
        chans = tuple(f"{name}.{dname}.{a}" for a in "xyz") if axes else (f"{name}.{dname}",)
        return Device(f"{name}.{dname}", kind, name, pin, None, rng, units, None, sma, chans)

    devices = (
        dev("led", "led", "3", (0.0, 1.0), "level"),
        dev("sma", "sma_wire", "pca:0", (0.0, 1.0), "level", SmaLimits(2.0, 10.0, 0.2, 2.0)),
        dev("ir", "ir_proximity", "14", (0.0, 4095.0), "counts"),
        dev("als", "ambient_light", "A1", (0.0, 4095.0), "counts"),
        dev("acc", "accelerometer", "0", (-2.0, 2.0), "g", axes=True),
    )
    channels = []
    for d in devices:
        direction = "output" if d.kind in ("led", "sma_wire") else "input"
        for c in d.channels:
            axis = c.rsplit(".", 1)[1] if d.kind == "accelerometer" else None
            channels.append(Channel(c, d.name, direction, axis, d.range))
    return Graph(
        sculpture="test", boards=(Board(name, None, "teensy3.2", None, pty, protocol),),
        devices=devices, channels=tuple(channels), drivers=(), nodes=(), activities=(), links=(),
        clusters=(), link_set=None, link_sets=(), profile=None, profiles=(),
    )


__all__ = ["BUILD", "REPO", "HostFirmware", "board_graph", "firmware_binary", "free_ports", "start_board"]
