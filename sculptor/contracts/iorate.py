"""How fast the runtime exchanges with the boards: the bound a node's period and samples must fit.

The runtime picks its I/O rate from :data:`IO_RATES` so that every node gets
its ``samples`` readings per period plus the exchange that carries its
action (sculptor.runtime.iocycle.io_period_for); `validate` refuses a node
that would need more than :data:`MAX_IO_RATE` (E304), so a file it accepts
is one the runtime can schedule.
"""

from __future__ import annotations

MAX_IO_RATE = 100.0
"""Hz; the Teensy link measured 30-55 exchanges per board per second, the new protocol aims at 1,000."""

IO_RATES = tuple(r for r in range(1, int(MAX_IO_RATE) + 1) if 10**9 % r == 0)
"""Hz whose cycle is a whole number of nanoseconds, so cycles land exactly on whole seconds."""


def exchanges_needed(samples: int, period: float) -> float:
    """Exchanges per second a node needs: its samples, and the one that carries its action, per period."""
    return (samples + 1) / period


def fits(samples: int, period: float) -> bool:
    """Whether the fastest I/O rate gives a node its samples every period."""
    return exchanges_needed(samples, period) <= MAX_IO_RATE + 1e-9


__all__ = ["IO_RATES", "MAX_IO_RATE", "exchanges_needed", "fits"]
