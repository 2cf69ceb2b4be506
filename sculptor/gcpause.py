"""Pausing Python's cyclic garbage collector around large acyclic work.

Compiling or writing a big sculpture allocates millions of small objects
that never form cycles; the collector's repeated full scans of them cost
up to 40 % of the time. :func:`paused_gc` switches it off for the block and
back on afterwards (reference counting still frees everything as usual).
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def paused_gc() -> Iterator[None]:
    """No cyclic collection inside the block; the previous state is restored after it."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
