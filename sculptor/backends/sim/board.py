"""One board of the simulated sculpture: writes its outputs, advances its physics, samples its inputs.

Index arrays, coupling weights and the reading layout are fixed at start so
an exchange is a handful of numpy operations on small arrays. Reading
layout: light sensors, then IR sensors (12-bit counts), then accelerometers
(3 axes each, g); only the channels the sculpture declares are returned.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from sculptor.backends.sim.constants import ADC_MAX, Physics
from sculptor.backends.sim.fin import Fins
from sculptor.backends.sim.ir import IrSensors
from sculptor.backends.sim.light import LightSensors
from sculptor.backends.sim.sculpture import AXES, SimDevice, SmaSpec
from sculptor.backends.sim.sma import SmaWires
from sculptor.backends.sim.world import World
from sculptor.runtime.backend import Event


@dataclass
class Shared:
    """Levels every board can feel: LEDs light neighbours, motors shake them."""

    led: np.ndarray
    motor: np.ndarray


@dataclass
class Coupling:
    """Global emitter indices and weights for one board's receivers."""

    index: np.ndarray
    weights: np.ndarray


class BoardPhysics:
    """The physics of one board.

    Parameters
    ----------
    name : str
    devices : dict
        Kind -> this board's devices of that kind.
    setters : dict
        Output channel -> (array, index) it writes: a shared LED or motor
        slot, or this board's SMA level array (filled in here for wires).
    light, vibration : Coupling
        What its light sensors see and what its Fins feel.
    world : World
    physics : Physics
    rng : numpy.random.Generator
        Sensor noise and mounting offsets of this board only.
    """

    def __init__(
        self,
        name: str,
        devices: dict[str, tuple[SimDevice, ...]],
        setters: dict[str, tuple[np.ndarray, int]],
        shared: Shared,
        light: Coupling,
        vibration: Coupling,
        world: World,
        physics: Physics,
        rng: np.random.Generator,
    ) -> None:
        self.name = name
        self.shared = shared
        self.world = world
        self.rng = rng
        self.t = 0.0
        wires = devices.get("sma_wire", ())
        self.wire_names = [w.name for w in wires]
        self.wires = SmaWires([w.sma or SmaSpec() for w in wires], physics.sma)
        self.sma_level = np.zeros(len(wires) + 1)  # the phantom wire's level stays 0
        self._limit = physics.sma.limit
        self._hot = np.zeros(len(wires) + 1, dtype=bool)
        self._any_hot = False
        self.setters = dict(setters)
        for i, w in enumerate(wires):
            for ch in w.channels:
                self.setters[ch] = (self.sma_level, i)
        als = devices.get("ambient_light", ())
        ir = devices.get("ir_proximity", ())
        acc = devices.get("accelerometer", ())
        # every input in one vector: light counts, IR counts, then x, y, z of each accelerometer
        a, i, n = len(als), len(als) + len(ir), len(als) + len(ir) + 3 * len(acc)
        self._signal, self._sigma, self._z, self._out = (np.zeros(n) for _ in range(4))
        sg, sd = self._signal, self._sigma
        self.light = LightSensors(light.index, light.weights, physics.light, sg[:a], sd[:a])
        self.ir = IrSensors(np.array([d.position[:2] for d in ir]).reshape(-1, 2),
                            np.array([d.facing for d in ir], dtype=float).reshape(-1, 2), physics.ir,
                            sg[a:i], sd[a:i])
        left, right = _wire_sides(acc, wires)
        mounting = rng.normal(0.0, physics.fin.mount_spread, size=(len(acc), 2))
        self.fins = Fins(left, right, mounting, vibration.index, vibration.weights, physics.fin,
                         sg[i:].reshape(-1, 3), sd[i:].reshape(-1, 3))
        self._fin_of_unit = {d.unit: k for k, d in enumerate(acc)}
        self._per_lsb = np.ones(n)
        self._per_lsb[i:] = 1.0 / physics.fin.lsb
        self._lsb = 1.0 / self._per_lsb
        self._low = np.zeros(n)
        self._high = np.full(n, ADC_MAX)
        self._low[i:], self._high[i:] = -physics.fin.full_scale / physics.fin.lsb, physics.fin.full_scale / physics.fin.lsb
        names, select = [], []
        for k, d in enumerate(als + ir):
            names.append(d.channels[0])
            select.append(k)
        for k, d in enumerate(acc):
            for ch, axis in zip(d.channels, d.axes):
                names.append(ch)
                select.append(i + 3 * k + AXES.index(axis))
        self.input_names = tuple(names)
        self._select = None if select == list(range(n)) else np.array(select, dtype=np.intp)

    def exchange(self, outputs: Mapping[str, float], t: float) -> tuple[dict[str, float], list[Event]]:
        """Hold ``outputs`` from the last exchange to ``t``; return every input's raw reading at ``t``."""
        events: list[Event] = []
        setters = self.setters
        for channel, level in outputs.items():
            try:
                array, i = setters[channel]
            except KeyError:
                raise ValueError(f"board '{self.name}' has no output channel '{channel}'") from None
            if not 0.0 <= level <= 1.0:
                events.append(Event(t, "fault", channel, {"reason": "level outside 0..1", "level": repr(level)}))
                level = min(max(level, 0.0), 1.0) if level == level else 0.0
            array[i] = level
        dt = t - self.t
        if dt < 0.0:
            raise ValueError(f"board '{self.name}': exchange at t={t} s is earlier than the last one at t={self.t} s")
        self.t = t
        if self.wires.size:
            self.wires.advance(self.sma_level, dt)
            self._check_heat(t, events)
        now = self.world.at(t)
        if self.light.size:
            self.light.write(self.shared.led, now.lux)
        if self.ir.size:
            self.ir.write(now.targets, now.radii)
        if self.fins.size:
            self.fins.write(self.wires.bend, self.shared.motor, self._touch(now.touches))
        # reading = round((signal + sigma * N(0, 1)) / lsb) * lsb, clipped to the device's range
        out = self._out
        np.multiply(self._sigma, self.rng.standard_normal(out=self._z), out=out)
        out += self._signal
        out *= self._per_lsb
        np.rint(out, out=out)
        np.minimum(np.maximum(out, self._low, out=out), self._high, out=out)
        out *= self._lsb
        values = out if self._select is None else out[self._select]
        return dict(zip(self.input_names, values.tolist())), events

    def _touch(self, touches: tuple[tuple[str, float], ...]) -> np.ndarray | None:
        if not touches:
            return None
        strength = np.zeros(self.fins.size)
        for unit, s in touches:
            i = self._fin_of_unit.get(unit)
            if i is not None:
                strength[i] += s
        return strength

    def _check_heat(self, t: float, events: list[Event]) -> None:
        """One ``fault`` event when a wire passes its limit, one more when it is back under."""
        if not self._any_hot and max(self.wires.theta.tolist()) <= self._limit:
            return
        hot = self.wires.theta > self._limit
        self._any_hot = bool(hot.any())
        if (hot != self._hot).any():
            for i in np.flatnonzero(hot != self._hot):
                reason = "sma wire above its continuous limit" if hot[i] else "sma wire back under its limit"
                events.append(Event(t, "fault", self.wire_names[i], {"reason": reason, "temperature": float(self.wires.theta[i])}))
            self._hot = hot

    def safe_state(self) -> None:
        """Every SMA wire off (LEDs and motors are zeroed in :class:`Shared` by the backend)."""
        self.sma_level[:] = 0.0


def _wire_sides(fins: tuple[SimDevice, ...], wires: tuple[SimDevice, ...]) -> tuple[np.ndarray, np.ndarray]:
    """For each accelerometer, the index of its unit's left and right wire (the phantom wire when absent).

    A wire whose name ends in ``l``/``left`` pulls left and ``r``/``right``
    right; otherwise a unit's first wire is left and its second right.
    """
    pad = len(wires)
    left, right = np.full(len(fins), pad, dtype=np.intp), np.full(len(fins), pad, dtype=np.intp)
    for k, fin in enumerate(fins):
        mine = [i for i, w in enumerate(wires) if w.unit == fin.unit]
        sides = {_side(wires[i].name): i for i in mine}
        ordered = iter(i for i in mine if _side(wires[i].name) is None)
        left[k] = sides.get("l", next(ordered, pad))
        right[k] = sides.get("r", next(ordered, pad))
    return left, right


def _side(name: str) -> str | None:
    last = name.rpartition(".")[2].lower()
    for side, words in (("l", ("left", "l")), ("r", ("right", "r"))):
        if any(last == w or last.endswith("_" + w) for w in words):
            return side
    return None
