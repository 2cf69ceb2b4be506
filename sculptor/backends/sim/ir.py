"""IR proximity sensors: distance to the nearest target in the beam, through a Sharp-like curve.

The GP2Y0A21YK's output voltage follows the datasheet fit d_cm = a V^-b
(a = 27.86, b = 1.15), i.e. V(d) = (a / d_cm)^(1/b), between about 8 cm and
80 cm; closer than ``peak_distance`` the output falls again. A 12-bit ADC at
3.3 V turns it into counts = 4095 V / 3.3. A sensor with nothing in its beam
sees the background (a wall or floor) at ``background`` metres; a scout IR
among shaken fronds sometimes sees a frond tip (thesis 4.5.1: the scout IR,
motor and LED pair sit between two fronds).
"""

from __future__ import annotations

import numpy as np

from sculptor.backends.sim.constants import ADC_MAX, IrConstants


def ir_counts(distance: np.ndarray | float, c: IrConstants) -> np.ndarray:
    """Noise-free 12-bit reading for a target at ``distance`` metres."""
    d = np.asarray(distance, dtype=float)
    far = (c.curve_a / 100.0) / np.maximum(d, c.peak_distance)
    far **= 1.0 / c.curve_b
    far *= ADC_MAX / c.vref
    # inside the blind zone the output falls linearly to 40 % at contact
    far *= np.minimum(0.4 + (0.6 / c.peak_distance) * d, 1.0)
    return np.minimum(far, ADC_MAX)


class IrSensors:
    """Every IR proximity sensor of the sculpture.

    Parameters
    ----------
    positions : ndarray of shape (n, 2)
        Plan positions in metres.
    facing : ndarray of shape (n, 2)
        Plan directions of the beams (normalised here).
    constants : IrConstants
    signal, sigma : ndarray, optional
        Where :meth:`write` puts the readings and their noise (the sculpture's
        reading vectors); new arrays when omitted.
    """

    def __init__(self, positions: np.ndarray, facing: np.ndarray, constants: IrConstants,
                 signal: np.ndarray | None = None, sigma: np.ndarray | None = None) -> None:
        self.positions = positions.reshape(-1, 2).astype(float)
        norm = np.linalg.norm(facing, axis=1, keepdims=True) if len(facing) else np.ones((0, 1))
        self.facing = facing.reshape(-1, 2) / np.where(norm > 0, norm, 1.0)
        self.c = constants
        self.size = len(self.positions)
        self._x, self._y = self.positions[:, :1], self.positions[:, 1:]
        self._fx, self._fy = self.facing[:, :1], self.facing[:, 1:]
        self._tan_half, self._sec_half = np.tan(constants.half_angle), 1.0 / np.cos(constants.half_angle)
        self._background = float(ir_counts(constants.background, constants))
        self._frond = float(ir_counts(min(constants.frond_distance, constants.background), constants))
        self._background_sigma = self.sigma_of(self._background)
        self._frond_sigma = self.sigma_of(self._frond)
        self._clear = False
        self._fronds: np.ndarray | None = None
        """Sensors only a frond took off the background in the last call (None: unknown, rewrite all)."""
        self.signal = np.zeros(self.size) if signal is None else signal
        self.sigma = np.zeros(self.size) if sigma is None else sigma
        self.seen = np.zeros(self.size, dtype=bool)
        """Sensors with a visitor or object (not a frond) in their cone at the last call."""

    def distance(self, targets: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """Metres from each sensor to the nearest target surface in its beam, or the background.

        A target is a disc (plan centre, radius); it is in the beam when the
        disc overlaps the cone of half-angle ``half_angle`` in front of the
        sensor: its distance from the beam's axis is at most
        ``along * tan(half_angle) + radius / cos(half_angle)``.
        """
        dx = targets[:, 0] - self._x
        dy = targets[:, 1] - self._y
        along = self._fx * dx
        along += self._fy * dy
        across = np.abs(self._fx * dy - self._fy * dx)
        reach = along * self._tan_half
        reach += radii * self._sec_half
        seen = across <= reach
        seen &= along > -radii
        surface = np.hypot(dx, dy)
        surface -= radii
        surface[~seen] = np.inf
        return np.maximum(np.minimum(surface.min(axis=1), self.c.background), 0.0)

    def write(self, targets: np.ndarray, radii: np.ndarray, fronds: np.ndarray | None = None) -> None:
        """Noise-free counts and noise standard deviation into :attr:`signal`, :attr:`sigma`.

        ``fronds`` indexes the sensors with a shaken frond's tip in their beam
        at this instant (None: none). With nothing in any beam the background
        is written only when the last call saw something.
        """
        signal, sigma = self.signal, self.sigma
        if len(targets) == 0:
            self.seen[:] = False
            # only what the last call set apart from the background needs writing back
            if not self._clear:
                if self._fronds is not None:
                    signal[self._fronds] = self._background
                    sigma[self._fronds] = self._background_sigma
                else:
                    signal[:] = self._background
                    sigma[:] = self._background_sigma
                self._clear, self._fronds = True, None
            if fronds is not None and fronds.size:
                signal[fronds] = self._frond
                sigma[fronds] = self._frond_sigma
                self._clear, self._fronds = False, fronds
            return
        self._fronds = None
        d = self.distance(targets, radii)
        np.less(d, self.c.background, out=self.seen)
        if fronds is not None and fronds.size:
            d[fronds] = np.minimum(d[fronds], self.c.frond_distance)
        signal[:] = ir_counts(d, self.c)
        np.multiply(signal, self.c.noise_slope, out=sigma)
        sigma += self.c.noise_floor
        self._clear = False

    def sigma_of(self, counts: float) -> float:
        """Noise standard deviation of a reading of ``counts``."""
        return self.c.noise_floor + self.c.noise_slope * counts
