"""The one adapter from the runtime graph to the physics' own description."""

from __future__ import annotations

from typing import Any

from sculptor.backends.sim.layout import default_positions
from sculptor.backends.sim.sculpture import SimDevice, SimSculpture, SmaSpec


def unit_of(device: str) -> str:
    """The unit a device belongs to: its name without the last part (``c1.f0.ir_f`` -> ``c1.f0``).

    Devices declared at the top level of a file (no dot: ``led``, ``als``)
    form the sculpture's root unit ``""`` together, so a one-Light file's LED
    lights its own sensor.
    """
    return device.rpartition(".")[0]


def sculpture_from_graph(graph: Any) -> SimSculpture:
    """Describe a compiled :class:`sculptor.graph.Graph` to the physics.

    Positions come from the graph when a device (or another device of its
    unit) has one, otherwise from :func:`default_positions`. SMA wires take
    ``max_on_time`` and ``cooldown`` from their declared limits.
    """
    axes = {c.name: c.axis for c in graph.channels}
    board_order = [b.name for b in graph.boards]
    units: dict[str, list[str]] = {b: [] for b in board_order}
    unit_kinds: dict[str, set[str]] = {}
    declared: dict[str, tuple[float, float, float]] = {}
    for d in graph.devices:
        unit = unit_of(d.name)
        if unit not in unit_kinds:
            units.setdefault(d.board, []).append(unit)
            unit_kinds[unit] = set()
        unit_kinds[unit].add(d.kind)
        if d.position is not None:
            declared.setdefault(unit, _xyz(d.position))
    placed = default_positions(units, unit_kinds)
    devices = []
    for d in graph.devices:
        unit = unit_of(d.name)
        position = _xyz(d.position) if d.position is not None else declared.get(unit, placed[unit])
        sma = SmaSpec(d.sma.max_on_time, d.sma.cooldown) if d.sma else None
        channels = tuple(d.channels)
        dev_axes = tuple(axes[c] for c in channels if axes[c] is not None)
        devices.append(SimDevice(d.name, d.kind, d.board, unit, position, channels, dev_axes, sma=sma))
    return SimSculpture(tuple(devices), tuple(board_order), tuple((b.name, b.ceilings) for b in graph.boards))


def _xyz(position: tuple[float, ...]) -> tuple[float, float, float]:
    """A 2-D position lies on the floor plan at the default Fin height."""
    p = tuple(float(v) for v in position)
    return (p[0], p[1], p[2] if len(p) > 2 else 2.0)
