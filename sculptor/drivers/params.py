"""Validation of driver parameters: one place that turns user values into arrays.

The compiler refuses bad declarations first; the drivers check again so a
hand-built graph or a direct library call can never configure an unsafe
driver (safety at each depth).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sculptor.devices.base import Property


def param_vector(prop: Property, value: float | Sequence[float] | np.ndarray, n: int) -> np.ndarray:
    """`value` broadcast to a float array of length `n`, checked against the bounds of ``prop``.

    ``prop`` is the parameter's row in sculptor.devices (its one home), so the
    driver refuses exactly what `validate` refuses (issue 18, defect 4).

    Raises
    ------
    ValueError
        Naming the parameter, the offending value and the allowed range.
    """
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    except (TypeError, ValueError) as exc:
        raise ValueError(f"driver parameter '{prop.name}' must be a number or {n} numbers, got {value!r}") from exc
    bad = ~np.isfinite(arr)
    if prop.lo is not None:
        bad |= arr <= prop.lo if prop.lo_open else arr < prop.lo
    if prop.hi is not None:
        bad |= arr >= prop.hi if prop.hi_open else arr > prop.hi
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"driver parameter '{prop.name}' is {float(arr[i])!r} (driver {i}); it must lie in {prop.interval()}")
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

