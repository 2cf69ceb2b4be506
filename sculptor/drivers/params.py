"""Validation of driver parameters: one place that turns user values into arrays.

The compiler refuses bad declarations first; the drivers check again so a
hand-built graph or a direct library call can never configure an unsafe
driver (safety at each depth).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def param_vector(
    name: str,
    value: float | Sequence[float] | np.ndarray,
    n: int,
    *,
    low: float,
    high: float = np.inf,
    low_inclusive: bool = True,
) -> np.ndarray:
    """`value` broadcast to a float array of length `n`, checked against its range.

    Raises
    ------
    ValueError
        Naming the parameter, the offending value and the allowed range.
    """
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    except (TypeError, ValueError) as exc:
        raise ValueError(f"driver parameter '{name}' must be a number or {n} numbers, got {value!r}") from exc
    bad_low = arr < low if low_inclusive else arr <= low
    bad = ~np.isfinite(arr) | bad_low | (arr > high)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        bracket = "[" if low_inclusive else "("
        raise ValueError(
            f"driver parameter '{name}' is {arr[i]!r} (driver {i}); it must lie in {bracket}{low}, {high}]"
        )
    return arr


def check_dt(dt: float) -> float:
    """A positive, finite time step in seconds."""
    dt = float(dt)
    if not math.isfinite(dt) or dt <= 0.0:
        raise ValueError(f"driver time step dt is {dt!r}; it must be a positive number of seconds")
    return dt


def clean_targets(targets: np.ndarray | Sequence[float], n: int, high: float | np.ndarray = 1.0) -> np.ndarray:
    """Targets as a float array in [0, high]; NaN becomes 0 (the safe state).

    ``fmax`` drops NaN in favour of 0, so two cheap ufuncs do all the cleaning.
    """
    arr = np.asarray(targets, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"expected {n} driver targets, got an array of shape {arr.shape}")
    return np.fmin(np.fmax(arr, 0.0), high)
