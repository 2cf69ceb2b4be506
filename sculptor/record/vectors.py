"""Vector columns (``sensors``, ``prediction``) as little-endian float64 blobs, without numpy.

Schema 3 stores a vector as its raw bytes: the writer process slices them out
of a tick batch as they arrived instead of formatting every float as JSON
text, which was half of its CPU per row (docs/benchmarks.md, ``## record``).
Readers turn a blob back into floats, or into the JSON text schema 2 stored.
"""

from __future__ import annotations

import json
import sys
from array import array
from collections.abc import Iterable
from itertools import accumulate


def little(code: str, data: bytes) -> array:
    """``data`` read as little-endian values of the ``array`` type ``code``."""
    a = array(code)
    a.frombytes(data)
    if sys.byteorder == "big":
        a.byteswap()
    return a


def to_little(code: str, values: Iterable[float]) -> bytes:
    """``values`` as little-endian bytes of the ``array`` type ``code`` ("d": a vector's blob)."""
    a = array(code, values)
    if sys.byteorder == "big":
        a.byteswap()
    return a.tobytes()


def from_blob(data: bytes) -> list[float]:
    """The floats of a vector blob."""
    return little("d", data).tolist()


def split(data: bytearray, lengths: list[int]) -> list[bytearray | None]:
    """Consecutive runs of ``lengths[i]`` float64 values of ``data`` as blobs (None for a length of -1).

    Slices of a ``bytearray``: sqlite3 binds those directly, while for ``bytes``
    it first looks for an adapter (about 0.2 us per value, per row).
    """
    ends = list(accumulate(8 * k if k > 0 else 0 for k in lengths))
    blobs = list(map(data.__getitem__, map(slice, [0, *ends[:-1]], ends)))
    if -1 in lengths:
        blobs = [None if k < 0 else b for k, b in zip(lengths, blobs)]
    return blobs


def as_json(value: bytes | str | None) -> str | None:
    """A stored vector as JSON text: a schema-3 blob formatted, a schema-2 JSON text as it is."""
    if isinstance(value, bytes):
        return json.dumps(from_blob(value))
    return value
