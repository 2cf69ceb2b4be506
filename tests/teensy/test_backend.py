"""The Teensy backend against the host-built firmware on a pty: real frames, real pins."""

import os
import select
import threading
import time
import tty

import pytest

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.backend import TeensyBackend
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.session import LinkOptions

from tests.firmware.vectors import rows, unhex

from .hostfw import board_graph

LED_PORT, SMA_PORT, IR_PORT, ALS_PORT, ACC_PORT = 0, 8, 24, 25, 36


@pytest.fixture
def backend():
    b = TeensyBackend(LinkOptions(reply_timeout=0.1))
    yield b
    b.close()


def test_outputs_reach_the_pins_and_inputs_come_back(board, backend):
    backend.start(board_graph(board.pty), seed=0)
    board.set_input(IR_PORT, 1234)
    board.set_input(ALS_PORT, 4095)
    board.set_input(ACC_PORT, 256, 0x10000 - 128, 0)  # +1 g, -0.5 g, 0 g
    expected = {"b0.ir": 1234.0, "b0.als": 4095.0, "b0.acc.x": 1.0, "b0.acc.y": -0.5, "b0.acc.z": 0.0}
    assert board.wait_for(lambda: backend.exchange("b0", {}, 0.0).values == expected)
    reading = backend.exchange("b0", {"b0.led": 0.5, "b0.sma": 0.25}, 0.01)
    assert not reading.stale and reading.values == expected
    assert board.wait_for(lambda: board.output(LED_PORT) == 2048 and board.output(SMA_PORT) == 1024)


def test_missing_channels_keep_their_level_and_nonsense_levels_go_safe(board, backend):
    backend.start(board_graph(board.pty), seed=0)
    backend.exchange("b0", {"b0.led": 1.0}, 0.0)
    backend.exchange("b0", {"b0.sma": 0.1}, 0.01)
    assert board.wait_for(lambda: board.output(LED_PORT) == 4095)
    backend.exchange("b0", {"b0.led": float("nan"), "b0.sma": 7.0}, 0.02)
    assert board.wait_for(lambda: board.output(LED_PORT) == 0)
    assert board.values_seen(SMA_PORT) <= {0, 410, 4095}  # 7.0 is clamped to full, never beyond


def test_safe_state_turns_every_output_off(board, backend):
    backend.start(board_graph(board.pty), seed=0)
    backend.exchange("b0", {"b0.led": 1.0, "b0.sma": 0.2}, 0.0)
    assert board.wait_for(lambda: board.output(LED_PORT) == 4095)
    backend.safe_state()  # the keeper's heartbeats go on, so only this can switch them off
    assert board.wait_for(lambda: board.output(LED_PORT) == 0 and board.output(SMA_PORT) == 0, timeout=1.0)
    assert board.switched_off_by_host(LED_PORT)


def test_heartbeats_keep_a_quiet_host_alive(board):
    # A 600 ms host timeout, 12 heartbeat intervals: a stall of the test's process on a loaded machine
    # must not pass for a missing heartbeat; a keeper that sends none still fails within the wait.
    backend = TeensyBackend(LinkOptions(reply_timeout=0.1), host_timeout_ms=600)
    try:
        backend.start(board_graph(board.pty), seed=0)
        backend.exchange("b0", {"b0.led": 0.75}, 0.0)
        assert board.wait_for(lambda: board.output(LED_PORT) == 3071)
        # No exchange for 1.8 s, three times the firmware's host timeout: the keeper's heartbeats hold it.
        assert not board.wait_for(lambda: board.output(LED_PORT) == 0, timeout=1.8)
        assert "safe" not in " ".join(board.events())
    finally:
        backend.close()


def test_a_second_run_on_the_same_board_fails_loudly(board, backend):
    backend.start(board_graph(board.pty), seed=0)
    other = TeensyBackend()
    with pytest.raises(HardwareError) as info:
        other.start(board_graph(board.pty), seed=0)
    assert "b0" in info.value.message and "already in use" in info.value.message


def test_a_missing_board_is_named_with_the_way_to_find_it(backend):
    graph = board_graph("/dev/sculptor-no-such-board", name="c3")
    with pytest.raises(HardwareError) as info:
        backend.start(graph, seed=0)
    assert "c3" in info.value.message and "sculptor devices" in info.value.hint


def test_a_declared_protocol_other_than_ours_is_refused(board, backend):
    with pytest.raises(HardwareError, match="declared with protocol 1; this sculptor speaks protocol 2"):
        backend.start(board_graph(board.pty, protocol=1), seed=0)


def test_a_pin_the_board_lacks_is_named_before_anything_is_driven(board, backend):
    import dataclasses

    graph = board_graph(board.pty)
    bad = dataclasses.replace(graph.devices[0], pin="7")  # pin 7 has no PWM on the Control Module
    graph = dataclasses.replace(graph, devices=(bad,) + graph.devices[1:])
    with pytest.raises(HardwareError) as info:
        backend.start(graph, seed=0)
    assert "b0.led" in info.value.message and "pin 7" in info.value.message


class OtherVersionBoard:
    """A board on a pty whose firmware speaks another protocol version.

    ``version`` 1: it answers what the version 1 firmware answered, from the
    bytes recorded of it (tests/vectors/legacy_v1.txt); 3: a later firmware,
    whose IDENTIFY the version 2 codec can read (its layout never changes).
    """

    def __init__(self, version: int):
        self.master, slave = os.openpty()
        tty.setraw(slave)
        self.path = os.ttyname(slave)
        self._slave = slave
        self._stop = False
        self.version = version
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self):
        recorded = {name: unhex(wire) for name, _, wire in rows("legacy_v1.txt")}
        decoder = p.Decoder()
        ports = tuple(p.PortInfo(kinds=0b1110, bits=8) for _ in range(8))
        while not self._stop:
            ready, _, _ = select.select([self.master], [], [], 0.05)
            if not ready:
                continue
            data = os.read(self.master, 4096)
            if self.version == 1:
                asked_v1 = recorded["identify_req_v1"] in data
                os.write(self.master, recorded["identify_v1" if asked_v1 else "bad_frame_v1"])
                continue
            for frame in decoder.feed(data):
                if isinstance(frame.message, p.IdentifyRequest):
                    me = p.Identify(3, (3, 0, 0), 0, 0, "future", ports, 99)
                    os.write(self.master, p.encode(me, frame.seq, frame.session, version=3))

    def close(self):
        self._stop = True
        self._thread.join()
        os.close(self.master)
        os.close(self._slave)


@pytest.mark.parametrize("version", [1, 3])
def test_a_board_with_other_firmware_is_refused_with_both_versions_and_the_fix(backend, version):
    other = OtherVersionBoard(version)
    try:
        with pytest.raises(HardwareError) as info:
            backend.start(board_graph(other.path), seed=0)
    finally:
        other.close()
    message = info.value.message
    assert "b0" in message and f"protocol version {version}" in message and "protocol version 2" in message
    assert "reflash" in info.value.hint


def test_sma_limits_hold_against_a_host_commanding_full_power(board, backend):
    import dataclasses

    from sculptor.graph import SmaLimits

    graph = board_graph(board.pty)
    sma = dataclasses.replace(graph.devices[1], sma=SmaLimits(0.3, 10.0, 0.2, 2.0))  # 300 ms at full power
    graph = dataclasses.replace(graph, devices=(graph.devices[0], sma) + graph.devices[2:])
    backend.start(graph, seed=0)
    events, start = [], time.monotonic()
    while time.monotonic() - start < 1.0:
        events += backend.exchange("b0", {"b0.sma": 1.0}, time.monotonic() - start).events
        time.sleep(0.01)
    assert 4095 in board.values_seen(SMA_PORT) and board.output(SMA_PORT) == 0  # cut, and kept off
    assert any(e.kind == "board" and e.detail == {"condition": "limited"} for e in events)


def test_heartbeats_do_not_keep_the_outputs_on_for_a_hung_host(board):
    backend = TeensyBackend(LinkOptions(reply_timeout=0.1, heartbeat_for=0.3))
    try:
        backend.start(board_graph(board.pty), seed=0)
        backend.exchange("b0", {"b0.led": 0.75}, 0.0)
        assert board.wait_for(lambda: board.output(LED_PORT) == 3071)
        # the runtime stops exchanging: 0.3 s of heartbeats, then the board's 200 ms timeout
        assert board.wait_for(lambda: board.output(LED_PORT) == 0, timeout=1.5)
    finally:
        backend.close()
