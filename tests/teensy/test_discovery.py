"""Board discovery by serial number, port or URL, and udev rules for declared boards."""

import pytest

from sculptor.backends.teensy.discovery import BoardTarget, PortInfo, resolve, resolve_cli, teensy_ports
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.udev import link_name, udev_rules

PORTS = [
    PortInfo("/dev/ttyACM0", "1234560", 0x16C0, 0x0483),
    PortInfo("/dev/ttyACM1", "7654320", 0x16C0, 0x0483),
    PortInfo("/dev/ttyUSB0", "1234560", 0x0403, 0x6001),  # same serial, not a Teensy
    PortInfo("/dev/ttyS0", None, None, None),
]


def test_only_teensy_vid_pid_counts():
    assert [p.device for p in teensy_ports(PORTS)] == ["/dev/ttyACM0", "/dev/ttyACM1"]


def test_serial_number_picks_the_right_port():
    assert resolve(BoardTarget("c2", serial="7654320"), PORTS) == "/dev/ttyACM1"
    assert resolve(BoardTarget("c1", serial="1234560"), PORTS) == "/dev/ttyACM0"


def test_explicit_port_or_url_wins():
    assert resolve(BoardTarget("c1", serial="1234560", port="/dev/sculptor-c1"), PORTS) == "/dev/sculptor-c1"
    assert resolve(BoardTarget("c1", port="socket://10.0.0.5:7000"), []) == "socket://10.0.0.5:7000"


def test_missing_board_names_it_and_says_how_to_find_it():
    with pytest.raises(HardwareError) as info:
        resolve(BoardTarget("c3", serial="999"), PORTS)
    assert "c3" in info.value.message and "999" in info.value.message
    assert "sculptor devices" in info.value.hint


def test_board_without_serial_or_port_is_refused():
    with pytest.raises(HardwareError, match="neither a serial number nor a port"):
        resolve(BoardTarget("c4"), PORTS)


def test_cli_board_argument():
    declared = [BoardTarget("c1", serial="1234560")]
    assert resolve_cli("c1", declared) is declared[0]
    assert resolve_cli("/dev/ttyACM3").port == "/dev/ttyACM3"
    assert resolve_cli("loop://").port == "loop://"
    with pytest.raises(HardwareError) as info:
        resolve_cli("c9", declared)
    assert "c1" in info.value.hint


def test_udev_rules_give_each_serial_board_a_stable_name():
    text = udev_rules([BoardTarget("c1", serial="1234560"), BoardTarget("c 2", port="/dev/ttyACM1")])
    rule = [line for line in text.splitlines() if not line.startswith("#")]
    assert len(rule) == 1
    assert 'ATTRS{idVendor}=="16c0"' in rule[0] and 'ATTRS{idProduct}=="0483"' in rule[0]
    assert 'ATTRS{serial}=="1234560"' in rule[0] and 'SYMLINK+="sculptor-c1"' in rule[0]
    assert "board c 2: no serial number" in text
    assert link_name("c 2/x") == "sculptor-c_2_x"


def test_a_cluster_name_stands_for_its_only_board():
    declared = [BoardTarget("c1.teensy", serial="1"), BoardTarget("c2.teensy", serial="2")]
    assert resolve_cli("c1", declared).name == "c1.teensy"
