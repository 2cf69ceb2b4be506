"""The optimised banks compute what the plain first version computed (tests/drivers/reference.py).

Random constants, time steps and target sequences (out of range, NaN, held
long enough to settle, and slow wires that trip the on-time limiter); every
step's levels and, at the end, every state array agree: exactly for the LED
bank (same products, same comparisons), to float rounding for the SMA bank,
which groups the PI terms differently. Its constants keep the loop gain
kp * k_heat * dt below 2, where the discrete PI loop is stable and damps those
differences (above it, a saturating loop amplifies any rounding difference,
however the terms are grouped; the safety tests cover that regime).
"""

import numpy as np
import pytest

from sculptor.drivers import LedDriverBank, SmaControllerBank

from . import reference

ROUNDING = dict(rtol=1e-12, atol=1e-14)


def _targets(rng, n, steps):
    """Targets in -0.5..1.5 with some NaN and some zeros, each row held for 1-40 steps."""
    rows = []
    while len(rows) < steps:
        row = rng.uniform(-0.5, 1.5, n)
        row[rng.random(n) < 0.1] = np.nan
        row[rng.random(n) < 0.2] = 0.0
        rows += [row] * int(rng.integers(1, 40))
    return rows[:steps]


def _dts(rng, steps):
    """Mostly one I/O period, sometimes another (the banks cache per-dt constants)."""
    return np.where(rng.random(steps) < 0.9, 1 / 16, rng.choice([0.005, 0.02, 0.05, 0.1], steps))


@pytest.mark.parametrize("n, seed", [(1, 0), (3, 1), (36, 2), (36, 3), (200, 4)])
def test_led_bank_equals_the_reference(n, seed):
    rng = np.random.default_rng(seed)
    bank = LedDriverBank(rng.uniform(0.01, 0.5, n), rng.choice([0.02, 0.05], n))
    state = {"levels_": np.zeros(n)}
    for targets, dt in zip(_targets(rng, n, 3000), _dts(rng, 3000)):
        assert np.array_equal(bank.step(targets, dt), reference.led_step(bank, state, targets, dt))


@pytest.mark.parametrize("n, seed", [(1, 0), (3, 1), (24, 2), (24, 3), (200, 4)])
def test_sma_bank_equals_the_reference(n, seed):
    rng = np.random.default_rng(seed)
    slow = rng.random(n) < 0.3  # slow wires boost long enough to trip the limiter
    bank = SmaControllerBank(
        rng.uniform(0.3, 1.0, n),
        k_heat=np.where(slow, 0.3, rng.uniform(0.5, 1.5, n)),
        k_cool=np.where(slow, 0.066, rng.uniform(0.1, 0.4, n)),
        kp=rng.uniform(0.0, 13.0, n),  # loop gain at most 13 * 1.5 * 0.1 < 2
        ki=rng.uniform(0.0, 0.01, n),
        max_on_time=rng.uniform(0.5, 3.0, n),
        cooldown=rng.choice([0.0, 2.0, 10.0], n),
    )
    state = {name: np.zeros(n) for name in SmaControllerBank.STATE}
    trips = 0
    for targets, dt in zip(_targets(rng, n, 3000), _dts(rng, 3000)):
        cooling = bank.cooldown_left_ > 0
        np.testing.assert_allclose(bank.step(targets, dt), reference.sma_step(bank, state, targets, dt), **ROUNDING)
        assert np.array_equal(bank.cooldown_left_ > 0, state["cooldown_left_"] > 0)
        trips += int(np.sum(~cooling & (bank.cooldown_left_ > 0)))
    for name in SmaControllerBank.STATE:
        np.testing.assert_allclose(getattr(bank, name), state[name], **ROUNDING, err_msg=name)
    assert trips > 0  # the limiter's trip and cool-down paths were exercised
