"""Fins: two SMA wires bend a Fin; its accelerometer reads gravity through the bend, plus shaking.

Wire contraction b_l, b_r (0..1, from :class:`SmaWires`) tilts the
accelerometer to pitch p and roll r (radians):

    p = p0 + pitch_span * (b_l + b_r) / 2,    r = r0 + roll_span * (b_r - b_l)

and it reads gravity in its own frame plus vibration and noise (g):

    a = (-sin p, sin r cos p, cos r cos p) + (noise + v) * N(0, 1)^3
    v = motor_amplitude * sum_m W_m u_m + touch(t)

p0, r0 are the Fin's mounting offsets, W_m the distance coupling of each
vibration motor (1 for the Fin's own frond motor). Readings are quantised
to the sensor's LSB and clipped to its full scale.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_array

from sculptor.backends.sim.constants import FinConstants


class Fins:
    """Every accelerometer of the sculpture and the wires that bend it.

    Parameters
    ----------
    left, right : ndarray of int
        For each accelerometer, the index of its unit's left / right wire in
        :class:`SmaWires`, or of the phantom cold wire (index
        ``SmaWires.size``) when the unit has no such wire.
    mounting : ndarray of shape (n, 2)
        Pitch and roll offsets of each accelerometer at rest (radians).
    motor_weights : scipy.sparse.csr_array or ndarray of shape (n, n_motors)
        How much each Fin feels each vibration motor.
    constants : FinConstants
    signal, sigma : ndarray of shape (n, 3), optional
        Where :meth:`write` puts the readings and their noise (the sculpture's
        reading vectors); new arrays when omitted.
    """

    def __init__(
        self,
        left: np.ndarray,
        right: np.ndarray,
        mounting: np.ndarray,
        motor_weights: csr_array | np.ndarray,
        constants: FinConstants,
        signal: np.ndarray | None = None,
        sigma: np.ndarray | None = None,
    ) -> None:
        self._sides = np.stack((left, right), axis=1)
        # (pitch, roll) = (b_l, b_r) @ mix + rest
        self._mix = np.array([[0.5 * constants.pitch_span, -constants.roll_span],
                              [0.5 * constants.pitch_span, constants.roll_span]])
        self._rest = mounting + np.array([constants.rest_pitch, 0.0])
        self.motor_gain = motor_weights * constants.motor_amplitude
        self.c = constants
        self.size = len(left)
        self.signal = np.zeros((self.size, 3)) if signal is None else signal
        self.sigma = np.zeros((self.size, 3)) if sigma is None else sigma
        # numpy's call overhead dominates at these sizes: buffers allocated once, outputs passed
        # positionally, constants as arrays (a Python scalar operand costs a conversion per call)
        self._angles, self._sin, self._cos = np.zeros((self.size, 2)), np.zeros((self.size, 2)), np.zeros((self.size, 2))
        self._sin_p, self._sin_r, self._cos_p, self._cos_r = self._sin[:, 0], self._sin[:, 1], self._cos[:, 0], self._cos[:, 1]
        self._x, self._y, self._z = self.signal[:, 0], self.signal[:, 1], self.signal[:, 2]
        self._shake = np.zeros(self.size)
        self._shake_column = self._shake[:, None]
        self._noise = np.full(self.size, float(constants.noise))
        self._dense = isinstance(self.motor_gain, np.ndarray)

    def write(self, bend: np.ndarray, motor_levels: np.ndarray, touch: np.ndarray | None) -> None:
        """Noise-free reading and its noise standard deviation (g) into :attr:`signal`, :attr:`sigma`.

        ``bend`` is every wire's contraction (phantom wire last),
        ``motor_levels`` every motor level of the sculpture, ``touch`` the
        extra shaking of each Fin or None.
        """
        angles = self._angles
        np.dot(bend[self._sides], self._mix, angles)
        _add(angles, self._rest, angles)
        _sin(angles, self._sin)
        _cos(angles, self._cos)
        _negative(self._sin_p, self._x)
        _multiply(self._sin_r, self._cos_p, self._y)
        _multiply(self._cos_r, self._cos_p, self._z)
        if self._dense:
            shake = np.dot(self.motor_gain, motor_levels, self._shake)
        else:
            shake = self._shake
            shake[...] = self.motor_gain @ motor_levels
        _add(shake, self._noise, shake)
        if touch is not None:
            _add(shake, touch, shake)
        self.sigma[...] = self._shake_column


_add, _multiply, _negative, _sin, _cos = np.add, np.multiply, np.negative, np.sin, np.cos
