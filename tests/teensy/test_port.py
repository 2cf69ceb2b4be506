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


def test_a_port_already_open_in_another_process_is_refused_with_its_name(pty_path):
    import subprocess
    import sys

    holder = subprocess.Popen([sys.executable, "-c", f"import os, time; os.open({pty_path!r}, os.O_RDWR); "
                               "print('open', flush=True); time.sleep(30)"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "open"
        with pytest.raises(HardwareError) as info:
            open_port("c1", pty_path)
        assert f"pid {holder.pid}" in info.value.message and "python" in info.value.message
    finally:
        holder.kill()
        holder.wait()
    open_port("c1", pty_path).close()  # free again once it let go


def test_an_open_port_is_in_the_terminal_s_exclusive_mode(pty_path):
    import fcntl
    import struct

    tiocgexcl = 0x80045440  # Linux: is TIOCEXCL set? (later opens without CAP_SYS_ADMIN get EBUSY)
    port = open_port("c1", pty_path)
    try:
        flag = fcntl.ioctl(port.fileno(), tiocgexcl, struct.pack("i", 0))
        assert struct.unpack("i", flag)[0] == 1
    finally:
        port.close()


def test_a_program_that_opens_the_port_while_it_is_being_opened_is_caught(pty_path, monkeypatch):
    # review 17: /proc was looked at only before the open, so one opening the port in between went unnoticed
    from sculptor.backends.teensy import port as port_module

    looks = iter([[], [(4242, "minicom")]])  # free at the first look; held by the time the port is exclusive
    monkeypatch.setattr(port_module, "holders", lambda path: next(looks))
    with pytest.raises(HardwareError, match=r"minicom \(pid 4242\)"):
        open_port("c1", pty_path)
    monkeypatch.setattr(port_module, "holders", lambda path: [])
    open_port("c1", pty_path).close()  # the refused open let the port go
