"""Numpy arrays as ``.npy`` bytes: plain data that loads without pickle."""

from __future__ import annotations

import io

import numpy as np

_MAGIC = b"\x93NUMPY\x01\x00"  # format version 1.0
_ALIGN = 64


def to_npy(array: object) -> bytes:
    """Encode one array as the bytes of a ``.npy`` file (no object arrays).

    The version 1.0 header is written here rather than by ``np.save``, which
    costs several times more per array (docs/benchmarks.md: 7 against 1.3 us);
    one snapshot round of the test bed saves some 700 arrays.
    """
    a = np.asarray(array)
    if a.dtype.hasobject or a.dtype.names is not None or a.dtype.subdtype is not None:
        buf = io.BytesIO()
        np.save(buf, a, allow_pickle=False)  # refuses object arrays; structured ones keep numpy's own header
        return buf.getvalue()
    header = f"{{'descr': '{a.dtype.str}', 'fortran_order': False, 'shape': {a.shape!r}, }}"
    pad = -(len(_MAGIC) + 2 + len(header) + 1) % _ALIGN
    text = (header + " " * pad + "\n").encode("latin1")
    return b"".join([_MAGIC, len(text).to_bytes(2, "little"), text, a.tobytes()])


def from_npy(data: bytes) -> np.ndarray:
    """Decode the bytes written by :func:`to_npy`; refuses pickled content."""
    return np.load(io.BytesIO(data), allow_pickle=False)
