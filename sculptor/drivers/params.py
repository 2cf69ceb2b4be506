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


ZERO = np.zeros(())
ONE = np.ones(())
"""0-d constants: a ufunc takes an array operand faster than a Python float (no conversion per call)."""
ZERO.flags.writeable = ONE.flags.writeable = False


def check_count(targets: np.ndarray | Sequence[float], n: int) -> None:
    """One target per driver; ufuncs refuse any other wrong shape but one that broadcasts, which this catches."""
    if len(targets) != n:
        raise ValueError(f"expected {n} driver targets, got {len(targets)}")

