"""The fault proxy itself: it must forward faithfully when told to and fault when told to."""

import os
import time
import tty

import pytest
import serial

from .faultproxy import FaultProxy


@pytest.fixture
def rig(tmp_path):
    master, slave = os.openpty()  # the "board" end is the master here
    tty.setraw(slave)
    proxy = FaultProxy(os.ttyname(slave), tmp_path / "board", seed=3)
    host = serial.Serial(str(tmp_path / "board"), timeout=3.0)  # reads return once their bytes are in
    yield proxy, host, master
    host.close()
    proxy.close()
    os.close(master)
    os.close(slave)


def _board_read(fd, n, timeout=1.0):
    data, end = b"", time.monotonic() + timeout
    while len(data) < n and time.monotonic() < end:
        try:
            data += os.read(fd, n - len(data))
        except BlockingIOError:
            time.sleep(0.001)
    return data


def test_clean_link_forwards_both_ways(rig):
    proxy, host, board = rig
    os.set_blocking(board, False)
    payload = bytes(range(256)) * 4
    host.write(payload)
    assert _board_read(board, len(payload)) == payload
    os.write(board, payload)
    assert host.read(len(payload)) == payload


def test_corruption_and_drops_change_bytes(rig):
    proxy, host, board = rig
    proxy.set_faults("to_host", corrupt=0.3, drop=0.1)
    os.write(board, bytes(200))
    got = host.read(150)  # of the ~180 bytes not dropped
    assert any(got) and proxy.to_host.counts.corrupted > 20 and proxy.to_host.counts.dropped > 5


def test_reorder_lets_later_bytes_overtake(rig):
    proxy, host, board = rig
    proxy.set_faults("to_host", reorder=0.5, reorder_delay=0.02)
    for i in range(20):
        os.write(board, bytes([i]))
        time.sleep(0.002)
    got = host.read(20)
    assert sorted(got) == list(range(20)) and list(got) != list(range(20))


def test_unplug_fails_the_host_and_replug_restores_the_path(rig):
    proxy, host, board = rig
    proxy.unplug()
    assert not proxy.link.exists()
    with pytest.raises(serial.SerialException):
        host.write(b"x")
        host.read(1)
    proxy.replug()
    again = serial.Serial(str(proxy.link), timeout=3.0)
    os.write(board, b"back")
    assert again.read(4) == b"back"
    again.close()
