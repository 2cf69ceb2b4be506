"""The whole simulated sculpture's physics, advanced in one vectorised pass per instant.

Every device kind lives in one array over all boards, so a pass costs the
same few numpy operations whether the sculpture has one board or thousands.
The first exchange at a new time advances everything from the last time
to it with the outputs held (zero-order hold, as PWM between two packets)
and samples every input; the other boards' exchanges at that time only read
their slice. Outputs written in an exchange take effect from its time on, so
a reading never depends on outputs sent after it was sampled.

Reading layout: light sensors, then IR sensors (12-bit counts), then x, y,
z of each accelerometer (g).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csr_array, diags_array
from scipy.spatial import cKDTree

from sculptor import devices
from sculptor.backends.sim.board_limits import BoardLimits
from sculptor.backends.sim.constants import ADC_MAX, Physics
from sculptor.backends.sim.coupling import neighbour_coupling
from sculptor.backends.sim.fin import Fins
from sculptor.backends.sim.ir import IrSensors
from sculptor.backends.sim.light import LightSensors
from sculptor.backends.sim.sculpture import AXES, SimDevice, SimSculpture, SmaSpec
from sculptor.backends.sim.sma import SmaWires
from sculptor.backends.sim.world import World
from sculptor.contracts.events import Event

ROLES = ("light", "motor", "wire", "light_sensor", "ir", "fin_sensor")
"""What the physics models; a device kind names one as its ``sim_role`` (docs/simulation.md)."""
_add, _multiply, _less, _rint = np.add, np.multiply, np.less, np.rint
_clip = np._core.umath.clip  # the ufunc itself: np.clip's Python wrapper costs more than the clip
DENSE_ENTRIES = 16_384
"""Couplings up to this many entries are kept dense: a dense product of a small matrix costs
about 1 us, scipy's sparse one about 8 us of call overhead (twice per instant)."""


@dataclass
class BoardSlots:
    """Where one board's outputs go and where its readings are."""

    names: tuple[str, ...]
    """Input channel names, in the order of ``take``."""
    take: np.ndarray
    """Indices of its readings in the sculpture's reading vector."""
    setters: dict[str, tuple[np.ndarray, int]]
    """Output channel -> (level array, index)."""
    events: list[Event] = field(default_factory=list)
    """Events of its devices not yet handed out."""


class SculpturePhysics:
    """Every device of a sculpture, its surroundings and its noise.

    Parameters
    ----------
    sculpture : SimSculpture
    world : World
    physics : Physics
    seed : int
        Seeds one numpy Generator for the sensor noise and the Fins'
        mounting offsets: the same seed and exchange times give the same readings.
    """

    def __init__(self, sculpture: SimSculpture, world: World, physics: Physics, seed: int) -> None:
        group = _grouper(sculpture)
        leds, motors, wires = group("light"), group("motor"), group("wire")
        als, ir, acc = group("light_sensor"), group("ir"), group("fin_sensor")
        mounting_seed, noise_seed = np.random.SeedSequence(seed).spawn(2)
        self.rng = np.random.default_rng(noise_seed)
        self.world = world
        self.t = 0.0
        self._sampled = False
        # outputs
        self.led, self.motor = np.zeros(len(leds)), np.zeros(len(motors))
        self.wires = SmaWires([w.sma or SmaSpec() for w in wires], physics.sma)
        self.sma_level = np.zeros(len(wires) + 1)  # the phantom wire's level stays 0
        self.board_limits = BoardLimits(sculpture, wires, self.sma_level)
        self.wire_names = [w.name for w in wires]
        self._wire_board = [w.board for w in wires]
        self._limit = physics.sma.limit
        self._hot = np.zeros(len(wires) + 1, dtype=bool)
        self._any_hot = False
        self.events_pending = False
        # readings: signal and noise sigma of every input, then the sampled values
        a, i, n = len(als), len(als) + len(ir), len(als) + len(ir) + 3 * len(acc)
        self._signal, self._sigma, self._z, self.readings = (np.zeros(n) for _ in range(4))
        sg, sd = self._signal, self._sigma
        brightness = np.array([_brightness(d, physics.light.led_brightness) for d in leds])
        lw = _coupling(als, leds, physics.light.neighbour_fraction, physics.light.neighbour_distance, physics.light.cutoff)
        self.light = LightSensors(_compact((lw @ diags_array(brightness)).tocsr()), physics.light, sg[:a], sd[:a])
        self.ir = IrSensors(np.array([d.position[:2] for d in ir], dtype=float).reshape(-1, 2),
                            np.array([d.facing for d in ir], dtype=float).reshape(-1, 2), physics.ir, sg[a:i], sd[a:i])
        self._frond_sensor, self._frond_motor = _fronds(ir, motors, physics.ir.frond_reach)
        self._flutter = physics.ir.frond_flutter
        self._frond_draw = np.zeros(len(self._frond_sensor))
        f = physics.fin
        mw = _coupling(acc, motors, f.motor_neighbour_fraction, f.motor_neighbour_distance, f.motor_cutoff)
        left, right = _wire_sides(acc, wires)
        mounting = np.random.default_rng(mounting_seed).normal(0.0, f.mount_spread, size=(len(acc), 2))
        self.fins = Fins(left, right, mounting, _compact(mw), f, sg[i:].reshape(-1, 3), sd[i:].reshape(-1, 3))
        self._fin_of_unit = {d.unit: k for k, d in enumerate(acc)}
        self._low, self._high = np.zeros(n), np.full(n, ADC_MAX)
        self._low[i:], self._high[i:] = -f.full_scale / f.lsb, f.full_scale / f.lsb
        # the counted inputs' LSB is 1: only the accelerometers' part needs scaling
        self._acc_readings = self.readings[i:]
        self._scaled = i < n
        self._per_acc_lsb = np.full(n - i, 1.0 / f.lsb)
        self._acc_lsb = 1.0 / self._per_acc_lsb
        self._frond_flutter = np.full(len(self._frond_sensor), float(self._flutter))
        self._frond_seen = np.zeros(len(self._frond_sensor), dtype=bool)
        self.boards = self._slots(sculpture.boards, als + ir, acc, i, leds, motors, wires)
        self._ir_names = [d.channels[0] for d in ir]
        self._ir_board = [d.board for d in ir]
        self._in_cone = np.zeros(len(ir), dtype=bool)

    def _slots(self, boards: tuple[str, ...], counted: tuple[SimDevice, ...], acc: tuple[SimDevice, ...],
               first_acc: int, leds: tuple[SimDevice, ...], motors: tuple[SimDevice, ...],
               wires: tuple[SimDevice, ...]) -> dict[str, BoardSlots]:
        """Each board's output setters and the indices of its readings (counted inputs, then axes)."""
        slots = {b: BoardSlots((), np.zeros(0, dtype=np.intp), {}) for b in boards}
        names: dict[str, list[str]] = {b: [] for b in boards}
        take: dict[str, list[int]] = {b: [] for b in boards}
        for k, d in enumerate(counted):
            names[d.board].append(d.channels[0])
            take[d.board].append(k)
        for k, d in enumerate(acc):
            for ch, axis in zip(d.channels, d.axes):
                names[d.board].append(ch)
                take[d.board].append(first_acc + 3 * k + AXES.index(axis))
        for array, members in ((self.led, leds), (self.motor, motors), (self.sma_level, wires)):
            for k, d in enumerate(members):
                slots[d.board].setters.update(dict.fromkeys(d.channels, (array, k)))
        for b in boards:
            slots[b].names, slots[b].take = tuple(names[b]), np.array(take[b], dtype=np.intp)
        return slots

    def advance(self, t: float) -> None:
        """Advance everything to ``t`` with the outputs held, then sample every input at ``t``.

        A second call at the same ``t`` does nothing: every board reads the same instant.
        """
        dt = t - self.t
        if dt < 0.0:
            raise ValueError(f"the simulated sculpture is at t={self.t} s; it cannot go back to t={t} s")
        if dt == 0.0 and self._sampled:
            return
        self.t, self._sampled = t, True
        if self.wires.size:
            self.wires.advance(self.sma_level, dt)
            self._check_heat(t)
        now = self.world.at(t)
        if self.light.size:
            self.light.write(self.led, now.lux)
        if self.ir.size:
            self.ir.write(now.targets, now.radii, self._fronds_in_beam())
            if len(now.targets) or self._in_cone.any():
                self._cones(t)
        if self.fins.size:
            self.fins.write(self.wires.bend, self.motor, self._touch(now.touches))
        # reading = round((signal + sigma * N(0, 1)) / lsb) * lsb, clipped to the device's range
        # (ufuncs in place, outputs positional, constants as arrays: call overhead dominates here)
        out = self.readings
        _multiply(self._sigma, self.rng.standard_normal(out=self._z), out)
        _add(out, self._signal, out)
        if self._scaled:
            acc = self._acc_readings
            _multiply(acc, self._per_acc_lsb, acc)
        _rint(out, out)
        _clip(out, self._low, self._high, out)
        if self._scaled:
            _multiply(acc, self._acc_lsb, acc)

    def _fronds_in_beam(self) -> np.ndarray | None:
        """IR sensors whose motor's shaken fronds flick into the beam now (chance flutter * level)."""
        if not self._frond_sensor.size:
            return None
        self.rng.random(out=self._frond_draw)
        chance = self.motor[self._frond_motor]
        _multiply(chance, self._frond_flutter, chance)
        return self._frond_sensor[_less(self._frond_draw, chance, self._frond_seen)]

    def _touch(self, touches: tuple[tuple[str, float], ...]) -> np.ndarray | None:
        if not touches:
            return None
        strength = np.zeros(self.fins.size)
        for unit, s in touches:
            k = self._fin_of_unit.get(unit)
            if k is not None:
                strength[k] += s
        return strength

    def _cones(self, t: float) -> None:
        """A ``cone`` event when a visitor or object comes into an IR sensor's cone (``entered`` true) or leaves
        it: the moments a response latency is measured from (docs/simulation.md)."""
        seen = self.ir.seen
        for k in np.flatnonzero(seen != self._in_cone):
            self.boards[self._ir_board[k]].events.append(Event(t, "cone", self._ir_names[k], {"entered": bool(seen[k])}))
            self.events_pending = True
        self._in_cone[:] = seen

    def _check_heat(self, t: float) -> None:
        """One ``fault`` event when a wire passes its limit, one more when it is back under."""
        if not self._any_hot and max(self.wires.theta.tolist()) <= self._limit:
            return
        hot = self.wires.theta > self._limit
        self._any_hot = bool(hot.any())
        for k in np.flatnonzero(hot != self._hot):
            reason = "sma wire above its continuous limit" if hot[k] else "sma wire back under its limit"
            detail = {"reason": reason, "temperature": float(self.wires.theta[k])}
            self.boards[self._wire_board[k]].events.append(Event(t, "fault", self.wire_names[k], detail))
            self.events_pending = True
        self._hot = hot

    def take_events(self) -> list[Event]:
        """Every board's events not yet handed out, boards in order."""
        events = []
        for slots in self.boards.values():
            events += slots.events
            slots.events = []
        self.events_pending = False
        return events

    def safe_state(self) -> None:
        """Every LED, motor and SMA wire off."""
        self.led[:] = 0.0
        self.motor[:] = 0.0
        self.sma_level[:] = 0.0


def _grouper(sculpture: SimSculpture) -> Callable[..., tuple[SimDevice, ...]]:
    """``group(role)``: the devices of that simulated role, boards in order, so each board's are contiguous."""
    board_order = {b: k for k, b in enumerate(sculpture.boards)}
    roles: dict[str, list[SimDevice]] = {}
    for d in sorted(sculpture.devices, key=lambda d: board_order[d.board]):
        roles.setdefault(d.role, []).append(d)

    def group(role: str) -> tuple[SimDevice, ...]:
        return tuple(roles.get(role, ()))

    return group


def _brightness(light: SimDevice, led_brightness: float) -> float:
    """A light's brightness relative to a high-power LED: its kind's, else the physics' small-LED constant."""
    own = devices.kind(light.kind).sim_brightness
    return led_brightness if own is None else own


def _coupling(receivers: tuple[SimDevice, ...], emitters: tuple[SimDevice, ...],
              fraction: float, half: float, cutoff: float) -> csr_array:
    """Sparse coupling of every receiver to every emitter by distance (own unit: 1)."""
    rp, ep = _positions(receivers), _positions(emitters)
    tree = cKDTree(ep) if len(emitters) else None
    return neighbour_coupling(rp, np.array([d.unit for d in receivers]), ep, np.array([d.unit for d in emitters]),
                              fraction, half, cutoff, tree)


def _compact(weights: csr_array) -> csr_array | np.ndarray:
    """``weights`` as a dense array when it is small (:data:`DENSE_ENTRIES`), else as it is."""
    return weights.toarray() if weights.shape[0] * weights.shape[1] <= DENSE_ENTRIES else weights


def _fronds(ir: tuple[SimDevice, ...], motors: tuple[SimDevice, ...], reach: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (IR sensor, motor of its unit within ``reach`` m): the sensor sits among that motor's fronds."""
    by_unit: dict[str, list[int]] = {}
    for k, m in enumerate(motors):
        by_unit.setdefault(m.unit, []).append(k)
    pairs = [(i, k) for i, d in enumerate(ir) for k in by_unit.get(d.unit, ())
             if np.linalg.norm(np.subtract(d.position, motors[k].position)) <= reach]
    return np.array([p[0] for p in pairs], dtype=np.intp), np.array([p[1] for p in pairs], dtype=np.intp)


def _positions(group: tuple[SimDevice, ...]) -> np.ndarray:
    return np.array([d.position for d in group], dtype=float).reshape(-1, 3)


def _wire_sides(fins: tuple[SimDevice, ...], wires: tuple[SimDevice, ...]) -> tuple[np.ndarray, np.ndarray]:
    """For each accelerometer, the index of its unit's left and right wire (the phantom wire when absent).

    A wire whose name ends in ``l``/``left`` pulls left and ``r``/``right``
    right; otherwise a unit's first wire is left and its second right.
    """
    phantom = len(wires)
    by_unit: dict[str, list[int]] = {}
    for k, w in enumerate(wires):
        by_unit.setdefault(w.unit, []).append(k)
    left, right = np.full(len(fins), phantom, dtype=np.intp), np.full(len(fins), phantom, dtype=np.intp)
    for k, fin in enumerate(fins):
        mine = by_unit.get(fin.unit, [])
        sides = {_side(wires[j].name): j for j in mine}
        unnamed = iter(j for j in mine if _side(wires[j].name) is None)
        left[k] = sides.get("l", next(unnamed, phantom))
        right[k] = sides.get("r", next(unnamed, phantom))
    return left, right


def _side(name: str) -> str | None:
    last = name.rpartition(".")[2].lower()
    for side, words in (("l", ("left", "l")), ("r", ("right", "r"))):
        if any(last == w or last.endswith("_" + w) for w in words):
            return side
    return None
