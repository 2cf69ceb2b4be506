"""Which channels of the runtime graph are the outputs and inputs of which board.

Only grouping here; wiring.py gives each device its port and fixes the
order on the wire (ascending port, an accelerometer's axes x, y, z).
"""

from __future__ import annotations

from dataclasses import dataclass

from sculptor import devices as kinds
from sculptor.graph import Board, Device, Graph, SmaLimits


@dataclass(frozen=True)
class Slot:
    """One output or input channel of a board, with the device it belongs to."""

    channel: str
    device: str
    kind: str
    pin: str | None
    address: int | None
    axis: str | None = None
    sma: SmaLimits | None = None


@dataclass(frozen=True)
class BoardLayout:
    """The ordered outputs and inputs of one declared board."""

    board: Board
    outputs: tuple[Slot, ...]
    inputs: tuple[Slot, ...]


def _slots(device: Device, graph_channels: dict[str, str | None]) -> list[Slot]:
    return [
        Slot(name, device.name, device.kind, device.pin, device.address, graph_channels.get(name), device.sma)
        for name in device.channels
    ]


def board_layouts(graph: Graph) -> dict[str, BoardLayout]:
    """The layout of every board of ``graph``, keyed by board name."""
    axes = {c.name: c.axis for c in graph.channels}
    layouts = {}
    for board in graph.boards:
        devices = tuple(sorted((d for d in graph.devices if d.board == board.name), key=lambda d: d.name))
        outputs = [s for d in devices if not kinds.kind(d.kind).is_sensor for s in _slots(d, axes)]
        inputs = [s for d in devices if kinds.kind(d.kind).is_sensor for s in _slots(d, axes)]
        layouts[board.name] = BoardLayout(board, tuple(outputs), tuple(inputs))
    return layouts
