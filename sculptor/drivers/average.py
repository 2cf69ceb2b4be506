"""Averaging: the mean of the last `window` samples of each channel.

A node reads its sensors many times per period and learns from their mean
(facts file: 15 samples per Light step, 20 per Half-Fin, 5 per Reflex), which
takes the noise out of a single ADC reading. A ring buffer holds the samples;
until it is full the mean is over the samples seen so far.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from sculptor.drivers.state import BankState


class AverageBank(BankState):
    """Sliding means of `channels` channels over the same window.

    Parameters
    ----------
    channels : int
        Number of channels averaged side by side.
    window : int
        Samples per mean, at least 1.
    """

    KIND = "average_bank"
    PARAMS = ("channels", "window")
    STATE = ("count_", "samples_")

    def __init__(self, channels: int, window: int):
        self.channels = _positive_int("channels", channels)
        self.window = _positive_int("window", window)
        self.count_ = np.zeros(1, dtype=np.int64)
        self.samples_ = np.zeros((self.window, self.channels))

    def add(self, values: Sequence[float] | np.ndarray) -> None:
        """Push one sample per channel (the oldest falls out once the window is full)."""
        row = np.asarray(values, dtype=float)
        if row.shape != (self.channels,):
            raise ValueError(f"expected {self.channels} samples, got an array of shape {row.shape}")
        self.samples_[self.count_[0] % self.window] = row
        self.count_[0] += 1

    def value(self) -> np.ndarray:
        """The mean of each channel over the window.

        Raises
        ------
        ValueError
            When nothing has been added yet.
        """
        filled = min(int(self.count_[0]), self.window)
        if filled == 0:
            raise ValueError("no samples to average yet: add() at least one sample before value()")
        return self.samples_[:filled].mean(axis=0)

    def reset(self) -> None:
        """Forget every sample (e.g. when a node's engine switches)."""
        self.count_[0] = 0

    def __len__(self) -> int:
        return self.channels


class Average:
    """One averaged channel: a bank of one, so the maths exists once."""

    def __init__(self, window: int):
        self.window = window
        self._bank = AverageBank(1, window)

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> Average:
        """From the graph's ``Driver.params`` dict (``window``)."""
        return cls(params["window"])

    def add(self, x: float) -> None:
        """Push one sample."""
        self._bank.add([x])

    def value(self) -> float:
        """The mean of the last `window` samples."""
        return float(self._bank.value()[0])

    def reset(self) -> None:
        """Forget every sample."""
        self._bank.reset()


def _positive_int(name: str, value: Any) -> int:
    """`value` as an int >= 1, or a ValueError naming the parameter."""
    try:
        number = int(value)
        whole = number == value
    except (TypeError, ValueError):
        whole = False
    if not whole or number < 1:
        raise ValueError(f"averaging parameter '{name}' is {value!r}; it must be a whole number of at least 1")
    return number
