"""LED driver: the exponential brightness ramp of thesis appendix C.2, eq. (C.15).

An LED's perceived brightness rises steeply at low PWM levels, so the driver
changes the level by a fixed *fraction of itself* per step (C.15), which is
the exponential of (C.16)-(C.17) and looks linear to the eye. The original
stepped once per Messenger cycle (about 20 ms); sculptor states the rate per
``step_period`` seconds and scales by the actual time step, so the ramp takes
the same time whatever rate the runtime steps the driver at.

Where sculptor differs from (C.15), on purpose (docs/drivers.md):

- a step never overshoots: it stops at the target instead of oscillating
  around it by one fraction;
- going down, a level that would fall below the seed level 1e-5 snaps to the
  target, so an LED told "off" really reaches 0 (C.15 only approaches it);
- targets are clipped to [0, 1] and NaN means 0 (the safe state).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy import copyto, fmax, fmin, less, multiply

from sculptor.devices.base import Property
from sculptor.graph import Device, Driver
from sculptor.devices.drivers import LED_DRIVER
from sculptor.drivers.params import ONE, ZERO, check_count, check_dt, param_vector
from sculptor.drivers.state import BankState, SingleDriver

SEED_LEVEL = 1e-5
"""First case of (C.15): a dark LED asked to light starts from this level."""

STEP_PERIOD = 0.02
"""Seconds per (C.15) step at which ``rate`` is stated (the original Messenger cycle)."""

RATE = LED_DRIVER.param("rate")
"""k of (C.15): its bounds and default are the declaration's (sculptor.devices.drivers)."""

_STEP_PERIOD = Property("step_period", "time", STEP_PERIOD, "seconds one (C.15) step of the rate stands for",
                        lo=0, lo_open=True)

_SEED = np.full((), SEED_LEVEL)  # 0-d, like params.ZERO: cheaper for a ufunc than a float
_SEED.flags.writeable = False


class LedDriverBank(BankState):
    """Many LED drivers stepped together over numpy arrays.

    Parameters
    ----------
    rates : array_like
        k of (C.15) per driver, the fraction of the current level added or
        removed per ``step_period``; 0 < k < 1 (test bed: 0.05 Light, 0.1 Reflex).
    step_period : float or array_like
        Seconds that one (C.15) step of ``rates`` stands for.
    """

    KIND = "led_driver_bank"
    PARAMS = ("rates", "step_period")
    STATE = ("levels_",)

    def __init__(self, rates: Sequence[float] | np.ndarray, step_period: float | np.ndarray = STEP_PERIOD):
        n = int(np.size(rates))
        self.rates = param_vector(RATE, rates, n)
        self.step_period = param_vector(_STEP_PERIOD, step_period, n)
        self.levels_ = np.zeros(n)
        self._up_log = np.log1p(self.rates) / self.step_period
        self._down_log = np.log1p(-self.rates) / self.step_period
        self._dt: float | None = None
        self._buffers = (self.levels_, np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool))
        self._view = self.levels_.view()
        self._view.flags.writeable = False

    @classmethod
    def from_params(cls, params: Sequence[Mapping[str, Any]]) -> LedDriverBank:
        """A bank from the graph's ``Driver.params`` dicts (``rate`` each)."""
        return cls([p["rate"] for p in params])

    @classmethod
    def from_graph(cls, drivers: Sequence[Driver], devices: Sequence[Device]) -> LedDriverBank:
        """A bank for the graph's ``drivers`` (the devices they drive need nothing of their own)."""
        return cls.from_params([d.params for d in drivers])

    @property
    def levels(self) -> np.ndarray:
        """Current output levels (read-only view, updated in place by :meth:`step`)."""
        return self._view

    def _prepare(self, dt: float) -> None:
        """Per-dt factors (1 ± k)^(dt / step_period); the runtime keeps one dt, so this runs once."""
        dt = check_dt(dt)
        self._up = np.exp(self._up_log * dt)
        self._down = np.exp(self._down_log * dt)
        self._dt = dt

    def step(self, targets: Sequence[float] | np.ndarray, dt: float) -> np.ndarray:
        """Advance every driver by `dt` seconds toward its target, eq. (C.15).

        Returns the new levels in 0..1 (the read-only :attr:`levels` view).
        """
        if dt != self._dt:
            self._prepare(dt)
        x, low, high, dark = self._buffers
        check_count(targets, len(x))
        # Clamping the target to [x * down, x * up] is (C.15) without overshoot:
        # down when x > target, up when x < target.
        multiply(x, self._down, low)
        multiply(x, self._up, high)
        # Below the seed level: a dimming LED lands on its target instead of approaching
        # it forever, and a dark one starts at the seed (C.15, first case).
        less(low, _SEED, dark)
        copyto(low, ZERO, where=dark)
        fmax(high, _SEED, high)
        # Target clipped to [0, 1], NaN as 0: fmax against low >= 0 drops NaN and
        # negatives, as a target of 0 would, and the last fmin caps at 1.
        fmax(targets, low, x)
        fmin(x, high, x)
        fmin(x, ONE, x)
        return self._view


class LedDriver(SingleDriver):
    """One LED driver: a bank of one, so the maths exists once.

    Parameters
    ----------
    rate : float
        k of (C.15), see :class:`LedDriverBank`.
    step_period : float
        Seconds that one (C.15) step of `rate` stands for.
    """

    BANK = LedDriverBank

    def __init__(self, rate: float = 0.05, step_period: float = STEP_PERIOD):
        self._bank = LedDriverBank([rate], step_period)

    @property
    def rate(self) -> float:
        """k of (C.15)."""
        return float(self._bank.rates[0])
