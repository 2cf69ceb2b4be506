"""SMA wires: Joule heating against Newton cooling, and the contraction it causes.

The continuous form of thesis eq. (C.12), with a normalised temperature
theta (0 = ambient, wire longest; :attr:`SmaConstants.limit` = the hottest
the wire may be held at):

    d theta / dt = k_heat * u**2 - k_cool * theta

With the level u held over a step (zero-order hold, as PWM between two
exchanges) it has the exact solution used here, stable for any step:

    theta(t + dt) = theta_ss + (theta(t) - theta_ss) * exp(-k_cool * dt),
    theta_ss = (k_heat / k_cool) * u**2
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sculptor.backends.sim.constants import SmaConstants
from sculptor.backends.sim.sculpture import SmaSpec


def thermal_constants(spec: SmaSpec, c: SmaConstants) -> tuple[float, float]:
    """(k_heat, k_cool) in 1/s that make a wire meet its spec.

    Cooling from the limit to ``rest_fraction`` of it takes ``spec.cooldown``:
    k_cool = ln(1 / rest_fraction) / cooldown. Full power from cold reaches
    the limit after ``spec.max_on_time``: limit = (k_heat / k_cool)
    (1 - exp(-k_cool max_on_time)).
    """
    if spec.max_on_time <= 0 or spec.cooldown <= 0:
        raise ValueError("an SMA wire needs a positive max_on_time and cooldown")
    k_cool = math.log(1.0 / c.rest_fraction) / spec.cooldown
    k_heat = c.limit * k_cool / (1.0 - math.exp(-k_cool * spec.max_on_time))
    return k_heat, k_cool


def continuous_level(spec: SmaSpec, c: SmaConstants) -> float:
    """The highest level the modelled wire can hold forever without passing its limit (x_c, eq. C.13b)."""
    k_heat, k_cool = thermal_constants(spec, c)
    return math.sqrt(c.limit * k_cool / k_heat)


class SmaWires:
    """Temperatures and contraction of every SMA wire of the sculpture.

    Parameters
    ----------
    specs : sequence of SmaSpec
        One per wire.
    constants : SmaConstants
    """

    def __init__(self, specs: Sequence[SmaSpec], constants: SmaConstants) -> None:
        if not 0.0 <= constants.bend_start < constants.bend_end:
            raise ValueError("SmaConstants needs 0 <= bend_start < bend_end")
        # one extra, never-driven "phantom" wire stays cold: Fins lacking a wire point at it
        pairs = [thermal_constants(s, constants) for s in specs] + [thermal_constants(SmaSpec(), constants)]
        self.size = len(specs)
        self.k_heat = np.array([p[0] for p in pairs], dtype=float)
        self.k_cool = np.array([p[1] for p in pairs], dtype=float)
        self._gain = self.k_heat / self.k_cool
        self.theta = np.zeros(len(pairs))
        self.peak = np.zeros(len(pairs))
        self.bend = np.zeros(len(pairs))
        # contraction: smoothstep of theta between bend_start and bend_end, tabulated finely
        self._bend_theta = np.linspace(constants.bend_start, constants.bend_end, 129)
        s = np.linspace(0.0, 1.0, 129)
        self._bend_value = s * s * (3.0 - 2.0 * s)
        self._dt = -1.0
        self._decay = np.ones(len(pairs))
        self._steady = np.zeros(len(pairs))

    def advance(self, level: np.ndarray, dt: float) -> None:
        """Advance every wire by ``dt`` seconds with ``level`` (0..1, phantom last) held.

        Sets :attr:`theta`, :attr:`peak` and :attr:`bend` (contraction 0..1, a
        smoothstep of theta between ``bend_start`` and ``bend_end``).
        """
        if abs(dt - self._dt) > 1e-9:
            self._dt = dt
            self._decay = np.exp(self.k_cool * -dt)
        steady = self._gain * level
        steady *= level
        theta = self.theta
        theta -= steady
        theta *= self._decay
        theta += steady
        np.maximum(self.peak, theta, out=self.peak)
        # numpy's compiled interp: np.interp's Python wrapper costs more than the interpolation
        self.bend = _interp(theta, self._bend_theta, self._bend_value, None, None)


_add, _subtract, _multiply, _maximum = np.add, np.subtract, np.multiply, np.maximum
_interp = np._core.multiarray.interp
