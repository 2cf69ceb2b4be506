"""Snapshot arrays are .npy files that numpy itself loads back exactly."""

from __future__ import annotations

import io

import numpy as np
import pytest

from sculptor.record.arrays import from_npy, to_npy

ARRAYS = [np.zeros((3, 4)), np.arange(5, dtype=np.int64), np.array(2.5), np.zeros((0, 3)), np.array([True, False]),
          np.asfortranarray(np.arange(6.0).reshape(2, 3)), np.arange(12.0).reshape(3, 4)[:, ::2],
          np.array([1, 2], dtype=">i4"), np.array([(1, 2.0)], dtype=[("a", "<i4"), ("b", "<f8")])]


@pytest.mark.parametrize("array", ARRAYS, ids=lambda a: f"{a.dtype.str}{a.shape}")
def test_an_array_round_trips_through_numpys_own_loader(array):
    data = to_npy(array)
    loaded = np.load(io.BytesIO(data), allow_pickle=False)
    assert loaded.dtype == array.dtype and loaded.shape == array.shape and np.array_equal(loaded, array)
    assert from_npy(data).tobytes() == np.ascontiguousarray(array).tobytes()
    head = int.from_bytes(data[8:10], "little") + 10
    assert data[:6] == b"\x93NUMPY" and head % 64 == 0 and data[head - 1:head] == b"\n"  # the format's alignment


def test_object_arrays_are_refused():
    with pytest.raises(ValueError):
        to_npy(np.array([{"a": 1}], dtype=object))
