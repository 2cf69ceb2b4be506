"""Numpy arrays as ``.npy`` bytes: plain data that loads without pickle."""

from __future__ import annotations

import io

import numpy as np


def to_npy(array: object) -> bytes:
    """Encode one array as the bytes of a ``.npy`` file (no object arrays)."""
    buf = io.BytesIO()
    np.save(buf, np.asarray(array), allow_pickle=False)
    return buf.getvalue()


def from_npy(data: bytes) -> np.ndarray:
    """Decode the bytes written by :func:`to_npy`; refuses pickled content."""
    return np.load(io.BytesIO(data), allow_pickle=False)
