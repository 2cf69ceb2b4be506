"""The simulated sculpture behind the runtime's Backend protocol (docs/contracts.md "Backend")."""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from sculptor.backends.sim.board import BoardPhysics, Coupling, Shared
from sculptor.backends.sim.constants import Physics
from sculptor.backends.sim.coupling import neighbour_coupling
from sculptor.backends.sim.from_graph import sculpture_from_graph
from sculptor.backends.sim.scenario import Scenario
from sculptor.backends.sim.sculpture import SimDevice, SimSculpture
from sculptor.backends.sim.world import World
from sculptor.runtime.backend import BoardReading

LED_KINDS = ("high_power_led", "led")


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
        self.boards: dict[str, BoardPhysics] = {}
        self.shared = Shared(np.zeros(0), np.zeros(0))

    def start(self, graph: Any, seed: int) -> None:
        """Build the physics of ``graph``; checks the scenario's names against it first."""
        self.scenario.validate_against(graph)
        self.start_sculpture(sculpture_from_graph(graph), seed)

    def start_sculpture(self, sculpture: SimSculpture, seed: int) -> None:
        """Build the physics straight from the physics' own description (no graph needed)."""
        p = self.physics
        world = World(self.scenario, sculpture, p)
        leds = sculpture.all_of(*LED_KINDS)
        motors = sculpture.all_of("vibration_motor")
        self.shared = Shared(np.zeros(len(leds)), np.zeros(len(motors)))
        brightness = np.array([1.0 if d.kind == "high_power_led" else p.light.led_brightness for d in leds])
        led_pos, motor_pos = _positions(leds), _positions(motors)
        led_tree = cKDTree(led_pos) if len(leds) else None
        motor_tree = cKDTree(motor_pos) if len(motors) else None
        setters: dict[str, tuple[np.ndarray, int]] = {}
        for array, group in ((self.shared.led, leds), (self.shared.motor, motors)):
            for i, d in enumerate(group):
                for ch in d.channels:
                    setters[ch] = (array, i)
        by_board: dict[str, dict[str, list[SimDevice]]] = {b: {} for b in sculpture.boards}
        board_of = {}
        for d in sculpture.devices:
            by_board[d.board].setdefault(d.kind, []).append(d)
            board_of.update(dict.fromkeys(d.channels, d.board))
        mine: dict[str, dict[str, tuple[np.ndarray, int]]] = {b: {} for b in sculpture.boards}
        for ch, setter in setters.items():
            mine[board_of[ch]][ch] = setter
        self.boards = {}
        for board, kinds in by_board.items():
            devices = {kind: tuple(ds) for kind, ds in kinds.items()}
            als, acc = devices.get("ambient_light", ()), devices.get("accelerometer", ())
            index, weights = neighbour_coupling(
                _positions(als), [d.unit for d in als], led_pos, [d.unit for d in leds],
                p.light.neighbour_fraction, p.light.neighbour_distance, p.light.cutoff, led_tree)
            light = Coupling(index, weights * brightness[index])
            index, weights = neighbour_coupling(
                _positions(acc), [d.unit for d in acc], motor_pos, [d.unit for d in motors],
                p.fin.motor_neighbour_fraction, p.fin.motor_neighbour_distance, p.fin.motor_cutoff, motor_tree)
            rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(zlib.crc32(board.encode()),)))
            self.boards[board] = BoardPhysics(board, devices, mine[board], self.shared, light, Coupling(index, weights), world, p, rng)

    def exchange(self, board: str, outputs: Mapping[str, float], t: float) -> BoardReading:
        """Hold ``outputs`` (levels 0..1) on ``board`` until ``t`` and read all its inputs at ``t``."""
        try:
            physics = self.boards[board]
        except KeyError:
            known = ", ".join(sorted(self.boards)) or "none (call start first)"
            raise ValueError(f"the simulated sculpture has no board '{board}'; boards: {known}") from None
        values, events = physics.exchange(outputs, t)
        return BoardReading(values, False, events)

    def safe_state(self) -> None:
        """Every LED, motor and SMA wire off."""
        self.shared.led[:] = 0.0
        self.shared.motor[:] = 0.0
        for b in self.boards.values():
            b.safe_state()

    def close(self) -> None:
        """Nothing to release; the physics is dropped."""
        self.boards = {}

    def sma_temperatures(self) -> dict[str, float]:
        """Normalised temperature of every SMA wire now (limit = ``physics.sma.limit``)."""
        return {n: float(v) for b in self.boards.values() for n, v in zip(b.wire_names, b.wires.theta)}

    def sma_peaks(self) -> dict[str, float]:
        """Hottest each SMA wire has been since start."""
        return {n: float(v) for b in self.boards.values() for n, v in zip(b.wire_names, b.wires.peak)}


def _positions(devices: tuple[SimDevice, ...]) -> np.ndarray:
    return np.array([d.position for d in devices], dtype=float).reshape(-1, 3)
