"""An interval with open or closed ends, as the parameter tables write it (lo, hi, lo_open, hi_open).

The CBLA table (sculptor.cbla.params), the device properties (sculptor.devices)
and the language's options (sculptor.lang.options) all bound their numbers so;
this is the one test of a number against such bounds and the one way to say
them in words, so a message never disagrees with the check. None for an end:
unbounded there.
"""

from __future__ import annotations


def within(x: float, lo: float | None, hi: float | None, lo_open: bool = False, hi_open: bool = False) -> bool:
    """Whether the finite number ``x`` lies within the bounds."""
    return not ((lo is not None and (x <= lo if lo_open else x < lo))
                or (hi is not None and (x >= hi if hi_open else x > hi)))


def in_words(lo: float | None, hi: float | None, lo_open: bool = False, hi_open: bool = False) -> str:
    """The bounds in words ("at least 1", "greater than 0 and below 1", "between 0 and 1"); "" when unbounded."""
    if lo is not None and hi is not None and not (lo_open or hi_open):
        return f"between {lo:g} and {hi:g}"
    low = None if lo is None else f"{'greater than' if lo_open else 'at least'} {lo:g}"
    high = None if hi is None else f"{'below' if hi_open else 'at most'} {hi:g}"
    return " and ".join(filter(None, (low, high)))
