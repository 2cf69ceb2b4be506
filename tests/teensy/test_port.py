"""Ports open exclusively: a second opener of the same board fails loudly."""

import os

import pytest

from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.port import open_port


@pytest.fixture
def pty_path():
    master, slave = os.openpty()
    yield os.ttyname(slave)
    os.close(master)
    os.close(slave)


def test_second_open_of_one_port_is_refused(pty_path):
    first = open_port("c1", pty_path)
    with pytest.raises(HardwareError) as info:
        open_port("c1", pty_path)
    assert "already in use" in info.value.message and pty_path in info.value.message
    first.close()
    open_port("c1", pty_path).close()  # free again once the first run lets go


def test_missing_port_names_board_and_hint():
    with pytest.raises(HardwareError) as info:
        open_port("c7", "/dev/does-not-exist-sculptor")
    assert "c7" in info.value.message and "sculptor devices" in info.value.hint


def test_bad_url_is_a_clear_error():
    with pytest.raises(HardwareError, match="bad port or URL"):
        open_port("c1", "nosuchscheme://x")


def test_url_opens():
    port = open_port("c1", "loop://")
    port.write(b"ok")
    assert port.read(2) == b"ok"
    port.close()
