"""The driver steps as first written (plain numpy, one ufunc per term): the oracle for the optimised banks.

The banks in sculptor/drivers trade readability for fewer numpy calls per
step; tests/drivers/test_equivalence.py checks that they still compute this.
Each function takes the bank (for its parameters), a dict of state arrays it
updates in place, the targets and dt.
"""

from __future__ import annotations

import numpy as np

SEED_LEVEL = 1e-5


def clean(targets, high=1.0):
    return np.fmin(np.fmax(np.asarray(targets, dtype=float), 0.0), high)


def led_step(bank, state, targets, dt):
    x = state["levels_"]
    t = clean(targets)
    up = np.exp(np.log1p(bank.rates) / bank.step_period * dt)
    down = np.exp(np.log1p(-bank.rates) / bank.step_period * dt)
    new = np.where(x < t, np.minimum(x * up, t), np.maximum(x * down, t))
    np.copyto(x, np.where(new < SEED_LEVEL, np.minimum(t, SEED_LEVEL), new))
    return x


def sma_step(bank, state, targets, dt):
    decay = np.exp(-bank.k_cool * dt)  # the exact (zero-order-hold) step of dT/dt = k_heat u - k_cool T
    heat = bank.k_heat * -np.expm1(-bank.k_cool * dt) / bank.k_cool  # (1 - decay), to the last bit for small k dt
    with np.errstate(divide="ignore"):
        drain = np.where(bank.cooldown > 0, bank.max_on_time / bank.cooldown, np.inf) * dt
    temp, cooldown_left = state["temp_"], state["cooldown_left_"]
    error = clean(targets) - temp
    integral = state["integral_"] + error * dt
    wanted = bank.kp * error + bank.ki * integral
    guard = (1.0 - temp * decay) / heat
    u = np.fmin(np.fmin(np.fmax(wanted, 0.0), bank.max_level), guard)
    np.copyto(u, 0.0, where=cooldown_left > 0.0)
    boost = state["boost_time_"]
    boost = np.where(u > bank.k_cool / bank.k_heat, boost + dt, np.fmax(boost - drain, 0.0))
    trip = boost > bank.max_on_time
    np.copyto(u, 0.0, where=trip)
    np.copyto(boost, 0.0, where=trip)
    np.copyto(state["boost_time_"], boost)
    np.fmax(cooldown_left - dt, 0.0, out=cooldown_left)
    np.copyto(cooldown_left, bank.cooldown, where=trip)
    np.copyto(state["integral_"], integral, where=u == wanted)
    np.copyto(state["levels_"], u)
    temp *= decay
    temp += heat * u
    return state["levels_"]
