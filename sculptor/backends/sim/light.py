"""Ambient light sensors lit by their own LED, their neighbours' LEDs and the room.

Reading of sensor i in 12-bit counts (clipped to 0..4095):

    S_i = dark + lux_gain * E(t) + own_gain * sum_j W_ij * s_j * u_j**gamma + noise
    noise ~ N(0, sigma_i),  sigma_i = noise_floor + noise_slope * (S_i - dark)

u_j is LED j's level, s_j its relative brightness (1 for a high-power LED),
W_ij the distance coupling of :func:`neighbour_coupling` (1 for the
sensor's own unit) and E(t) the ambient light in lux.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_array

from sculptor.backends.sim.constants import LightConstants


class LightSensors:
    """Every ambient light sensor of the sculpture.

    Parameters
    ----------
    weights : scipy.sparse.csr_array or ndarray of shape (n_sensors, n_leds)
        Coupling W times brightness s of each LED.
    constants : LightConstants
    signal, sigma : ndarray, optional
        Where :meth:`write` puts the readings and their noise; new arrays when omitted.
    """

    def __init__(self, weights: csr_array | np.ndarray, constants: LightConstants,
                 signal: np.ndarray | None = None, sigma: np.ndarray | None = None) -> None:
        self.gain = weights * constants.own_gain
        self.c = constants
        self.size = weights.shape[0]
        self.signal = np.zeros(self.size) if signal is None else signal
        self.sigma = np.zeros(self.size) if sigma is None else sigma
        self._dense = isinstance(self.gain, np.ndarray)
        # buffers and constants as arrays: numpy's per-call overhead dominates at these sizes
        self._brightness = np.zeros(weights.shape[1])
        self._gamma = np.full(weights.shape[1], float(constants.gamma))
        self._slope = np.full(self.size, float(constants.noise_slope))
        self._floor = np.full(self.size, float(constants.noise_floor - constants.noise_slope * constants.dark))
        self._lux = None
        self._offset = np.zeros(self.size)

    def write(self, led_levels: np.ndarray, lux: float) -> None:
        """Noise-free counts and noise standard deviation into :attr:`signal`, :attr:`sigma`."""
        signal, sigma = self.signal, self.sigma
        brightness = _power(led_levels, self._gamma, self._brightness)
        if self._dense:
            np.dot(self.gain, brightness, signal)
        else:
            signal[...] = self.gain @ brightness
        if lux != self._lux:
            self._lux = lux
            self._offset.fill(self.c.dark + self.c.lux_gain * lux)
        _add(signal, self._offset, signal)
        _multiply(signal, self._slope, sigma)
        _add(sigma, self._floor, sigma)


_add, _multiply, _power = np.add, np.multiply, np.power
