"""Averaging over a sliding window of samples."""

import numpy as np
import pytest

from sculptor.drivers import Average, AverageBank


def test_mean_of_partial_then_sliding_window():
    a = Average(3)
    a.add(3.0)
    assert a.value() == 3.0
    a.add(6.0)
    assert a.value() == 4.5
    for x in (9.0, 12.0):
        a.add(x)
    assert a.value() == pytest.approx((6 + 9 + 12) / 3)


def test_bank_averages_channels_independently_and_resets():
    bank = AverageBank(2, window=2)
    for row in ([1, 10], [3, 20], [5, 30]):
        bank.add(row)
    assert np.allclose(bank.value(), [4.0, 25.0])
    bank.reset()
    with pytest.raises(ValueError, match="no samples"):
        bank.value()


def test_state_round_trip():
    bank = AverageBank(2, window=4)
    for i in range(6):
        bank.add([i, -i])
    meta, arrays = bank.get_state()
    copy = AverageBank.from_state(meta, arrays)
    copy.add([100, 0])
    bank.add([100, 0])
    assert np.array_equal(bank.value(), copy.value())


@pytest.mark.parametrize("window", [0, -1, 2.5, "3"])
def test_bad_window_names_the_parameter(window):
    with pytest.raises(ValueError, match="'window'"):
        Average(window)


def test_wrong_number_of_samples():
    with pytest.raises(ValueError, match="expected 2 samples"):
        AverageBank(2, 3).add([1.0])
