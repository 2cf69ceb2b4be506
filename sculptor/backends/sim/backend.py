"""The simulated sculpture behind the runtime's Backend protocol (docs/contracts.md "Backend")."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from sculptor.backends.sim.constants import Physics
from sculptor.backends.sim.from_graph import sculpture_from_graph
from sculptor.backends.sim.physics import SculpturePhysics
from sculptor.backends.sim.scenario import Scenario
from sculptor.backends.sim.sculpture import SimSculpture
from sculptor.backends.sim.world import World
from sculptor.contracts.backend import BatchExchange, BatchReading, BoardReading
from sculptor.contracts.events import Event


class SimBackend:
    """A whole simulated sculpture and its visitors; deterministic from the seed.

    Parameters
    ----------
    scenario : Scenario, optional
        Visitors, objects, touches and ambient light (engine switches and
        durations are for the runtime). None: an empty, dim room.
    physics : Physics, optional
        Constants of every model (docs/simulation.md).
    """

    def __init__(self, scenario: Scenario | None = None, physics: Physics | None = None) -> None:
        self.scenario = scenario or Scenario()
        self.physics = physics or Physics()
        self.sculpture: SculpturePhysics | None = None

    def start(self, graph: Any, seed: int) -> None:
        """Build the physics of ``graph``; checks the scenario's names against it first.

        Raises
        ------
        ScenarioError
            When the scenario names a sensor, Fin, cluster or node the graph lacks.
        """
        self.scenario.validate_against(graph)
        self.start_sculpture(sculpture_from_graph(graph), seed)

    def start_sculpture(self, sculpture: SimSculpture, seed: int) -> None:
        """Build the physics straight from the physics' own description (no graph needed)."""
        self.sculpture = SculpturePhysics(sculpture, World(self.scenario, sculpture, self.physics), self.physics, seed)

    def exchange(self, board: str, outputs: Mapping[str, float], t: float) -> BoardReading:
        """Read all of ``board``'s inputs at ``t``, then hold ``outputs`` (levels 0..1) from ``t`` on,
        within the board's SMA limits (:mod:`sculptor.backends.sim.board_limits`).

        Raises
        ------
        ValueError
            For an unknown board or output channel, or a time before the last exchange's.
        """
        s = self.sculpture
        slots = s.boards.get(board) if s is not None else None
        if slots is None:
            known = ", ".join(sorted(s.boards)) if s is not None else "none (call start first)"
            raise ValueError(f"the simulated sculpture has no board '{board}'; boards: {known}")
        s.advance(t)
        values = dict(zip(slots.names, s.readings[slots.take].tolist()))
        events, slots.events = slots.events, []
        setters = slots.setters
        for channel, level in outputs.items():
            try:
                array, i = setters[channel]
            except KeyError:
                raise ValueError(f"board '{board}' has no output channel '{channel}'") from None
            array[i] = _checked(channel, level, t, events)
        s.board_limits.apply(board, t, events)
        return BoardReading(values, False, events)

    def batch_exchange(self, outputs: Sequence[str], inputs: Sequence[str]) -> BatchExchange:
        """Every board in one call: the same readings, levels and events as one :meth:`exchange` per board.

        Raises
        ------
        ValueError
            For a channel no board has, or before :meth:`start`.
        """
        if self.sculpture is None:
            raise ValueError("the simulated sculpture has no boards yet; call start first")
        return _Batch(self.sculpture, outputs, inputs)

    def safe_state(self) -> None:
        """Every LED, motor and SMA wire off."""
        if self.sculpture is not None:
            self.sculpture.safe_state()

    def close(self) -> None:
        """Nothing to release: the last state stays readable (e.g. :meth:`sma_peaks`) after a run."""

    def sma_temperatures(self) -> dict[str, float]:
        """Normalised temperature of every SMA wire now (limit = ``physics.sma.limit``)."""
        s = self.sculpture
        return dict(zip(s.wire_names, s.wires.theta.tolist())) if s else {}

    def sma_peaks(self) -> dict[str, float]:
        """Hottest each SMA wire has been since start."""
        s = self.sculpture
        return dict(zip(s.wire_names, s.wires.peak.tolist())) if s else {}


def _checked(channel: str, level: float, t: float, events: list[Event]) -> float:
    """``level`` clamped to 0..1 (NaN: 0), with a ``fault`` event when it was outside."""
    if 0.0 <= level <= 1.0:
        return level
    events.append(Event(t, "fault", channel, {"reason": "level outside 0..1", "level": repr(level)}))
    return min(max(level, 0.0), 1.0) if level == level else 0.0


class _Batch:
    """One exchange of every board: a gather of the readings and a scatter of the levels per output array."""

    def __init__(self, s: SculpturePhysics, outputs: Sequence[str], inputs: Sequence[str]) -> None:
        setter, reading = {}, {}
        for slots in s.boards.values():
            setter.update(slots.setters)
            reading.update(zip(slots.names, slots.take.tolist()))
        for channel in (*outputs, *inputs):
            if channel not in setter and channel not in reading:
                raise ValueError(f"the simulated sculpture has no channel '{channel}'")
        self.s, self.outputs = s, tuple(outputs)
        self.take = np.array([reading[c] for c in inputs], dtype=np.intp)
        self.values = np.zeros(len(self.take))
        by_array: dict[int, tuple[np.ndarray, list[int], list[int]]] = {}
        for pos, channel in enumerate(outputs):
            array, i = setter[channel]
            _, index, where = by_array.setdefault(id(array), (array, [], []))
            index.append(i)
            where.append(pos)
        self.scatter = [(a, np.array(ix, dtype=np.intp), np.array(pos, dtype=np.intp)) for a, ix, pos in by_array.values()]

    def __call__(self, levels: np.ndarray, t: float) -> BatchReading:
        s = self.s
        s.advance(t)
        values = s.readings[self.take]  # a fresh gather is cheaper than take(out=) at these sizes
        events = s.take_events() if s.events_pending else []
        if levels.size and not (0.0 <= _min(levels) and _max(levels) <= 1.0):
            levels = np.array([_checked(c, v, t, events) for c, v in zip(self.outputs, levels.tolist())])
        for array, index, pos in self.scatter:
            array[index] = levels[pos]
        s.board_limits.apply(None, t, events)
        return BatchReading(values, _NO_BOARD, events)


_NO_BOARD: frozenset[str] = frozenset()
_min, _max = np.minimum.reduce, np.maximum.reduce  # without ndarray.min's and max's Python wrappers
