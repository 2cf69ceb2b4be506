"""The sculpture's surroundings over time: visitors, placed objects, touches, ambient light.

Built once from a :class:`Scenario` and the sculpture's layout (names in the
scenario become plan positions); :meth:`World.at` answers for one time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sculptor.backends.sim.constants import Physics
from sculptor.backends.sim.scenario import Ambient, Problem, Scenario, ScenarioError, suggest
from sculptor.backends.sim.sculpture import SimSculpture


@dataclass
class Surroundings:
    """What the sensors can see at one instant."""

    targets: np.ndarray
    """(K, 2) plan centres of visitors and objects present."""
    radii: np.ndarray
    """(K,) their radii in metres."""
    lux: float
    """Ambient light."""
    touches: tuple[tuple[str, float], ...]
    """(unit, strength in g) of every touch going on."""


class World:
    """Positions of everything around the sculpture as functions of time."""

    def __init__(self, scenario: Scenario, sculpture: SimSculpture, physics: Physics) -> None:
        self._places = _places(sculpture)
        problems: list[Problem] = []
        visitor_radius, object_radius = physics.ir.visitor_radius, physics.ir.object_radius
        self._paths = []
        for i, v in enumerate(scenario.visitors, 1):
            radius = v.radius if v.radius is not None else visitor_radius
            xy = [self._point(p.near, p.distance + radius, (p.x, p.y), f"visitor[{i}].path[{j}].near", problems)
                  for j, p in enumerate(v.path, 1)]
            times = np.array([p.at for p in v.path])
            end = times[-1] if len(times) > 1 else np.inf
            self._paths.append((times, np.array([q[0] for q in xy]), np.array([q[1] for q in xy]), times[0], end, radius))
        self._objects = []
        for i, o in enumerate(scenario.objects, 1):
            radius = o.radius if o.radius is not None else object_radius
            centre = self._point(o.sensor, o.distance + radius, None, f"object[{i}].in_front_of", problems)
            self._objects.append((o.start, o.end, centre, radius))
        fins = {d.unit for d in sculpture.devices if d.role == "fin_sensor"}
        units = {d.name: d.unit for d in sculpture.devices}
        self._touches = []
        for i, t in enumerate(scenario.touches, 1):
            unit = units.get(t.unit, t.unit)
            if unit not in fins:
                problems.append(Problem(f"touch[{i}].fin", f"no Fin with an accelerometer called '{t.unit}'", suggest(t.unit, sorted(fins))))
            strength = t.strength if t.strength is not None else physics.fin.touch_strength
            self._touches.append((t.start, t.end, unit, strength))
        if problems:
            raise ScenarioError(problems, scenario.source)
        self._light_t, self._light_lux = _ambient_keyframes(scenario.ambient, physics.ambient_lux)
        self._light_changes = len(self._light_t) > 1
        self._nobody, self._no_radii = np.zeros((0, 2)), np.zeros(0)
        # nothing in the scenario changes over time: the same (empty) surroundings at every t
        self._still = None if (self._paths or self._objects or self._touches or self._light_changes) \
            else Surroundings(self._nobody, self._no_radii, self._light_lux[0], ())

    def _point(self, name: str | None, offset: float, xy: tuple | None, where: str,
               problems: list[Problem]) -> tuple[float, float]:
        """``xy``, or ``offset`` m in front of the device or unit ``name`` (a problem when unknown)."""
        if name is None:
            return xy
        if name not in self._places:
            problems.append(Problem(where, f"no device or unit '{name}'", suggest(name, sorted(self._places))))
            return (0.0, 0.0)
        (x, y), (fx, fy) = self._places[name]
        return (x + offset * fx, y + offset * fy)

    def at(self, t: float) -> Surroundings:
        """Everything present at time ``t`` (seconds)."""
        if self._still is not None:
            return self._still
        centres, radii = [], []
        for times, xs, ys, start, end, radius in self._paths:
            if start <= t <= end:
                centres.append((float(np.interp(t, times, xs)), float(np.interp(t, times, ys))))
                radii.append(radius)
        for start, end, centre, radius in self._objects:
            if start <= t < end:
                centres.append(centre)
                radii.append(radius)
        touches = tuple((unit, s) for start, end, unit, s in self._touches if start <= t < end)
        lux = float(np.interp(t, self._light_t, self._light_lux)) if self._light_changes else self._light_lux[0]
        if not centres:
            return Surroundings(self._nobody, self._no_radii, lux, touches)
        return Surroundings(np.array(centres, dtype=float), np.array(radii, dtype=float), lux, touches)


def _places(sculpture: SimSculpture) -> dict[str, tuple[tuple[float, float], tuple[float, float]]]:
    """Plan position and facing of every device and unit (a unit is where its first IR sensor is)."""
    chosen = {}
    for d in sculpture.devices:
        current = chosen.get(d.unit)
        if current is None or (d.role == "ir" and current.role != "ir"):
            chosen[d.unit] = d
    places = {d.name: ((d.position[0], d.position[1]), _unit(d.facing)) for d in sculpture.devices}
    for unit, d in chosen.items():
        places.setdefault(unit, places[d.name])
    return places


def _unit(v: tuple[float, float]) -> tuple[float, float]:
    n = float(np.hypot(*v)) or 1.0
    return (v[0] / n, v[1] / n)


def _ambient_keyframes(ambient: Ambient, default: float) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise-linear lux(t): each change ramps from the level before it over ``over`` seconds."""
    level = ambient.lux if ambient.lux is not None else default
    times, levels = [0.0], [level]
    for c in ambient.changes:
        times += [c.at, c.at + max(c.over, 1e-9)]
        levels += [level, c.lux]
        level = c.lux
    return np.array(times), np.array(levels)
