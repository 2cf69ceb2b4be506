"""The host-built firmware on a pty, driven through the real Python codec."""

from __future__ import annotations

import subprocess
import time

from sculptor.backends.teensy import protocol as p
from tests.firmware.conftest import FREE
from tests.firmware.harness import HostFirmware, Link
from tests.firmware.vectors import rows, unhex

CONFIG = p.Configure(
    ports=(
        p.PortConfig(0, p.KIND_LED),
        p.PortConfig(8, p.KIND_SMA),
        p.PortConfig(12, p.KIND_MOTOR),
        p.PortConfig(24, p.KIND_IR),
        p.PortConfig(25, p.KIND_ALS),
        p.PortConfig(36, p.KIND_ACC),
    )
)


def test_identify_reports_port_map_and_versions(board):
    ident = board.request(p.IdentifyRequest())
    assert isinstance(ident, p.Identify)
    assert ident.protocol_version == p.PROTOCOL_VERSION
    assert ident.board_id == "c1"
    assert ident.capabilities & p.CAP_SIMULATED and ident.capabilities & p.CAP_SMA_LIMITS
    assert ident.reset_cause == p.RESET_POWER_ON
    assert ident.challenge != 0 and board.request(p.IdentifyRequest()).challenge != ident.challenge
    assert len(ident.ports) == 42
    assert ident.ports[0].supports(p.KIND_SMA) and ident.ports[0].bits == 8
    assert ident.ports[8].bits == 12 and not ident.ports[8].supports(p.KIND_IR)
    assert ident.ports[24].supports(p.KIND_IR) and ident.ports[24].supports(p.KIND_ALS)
    assert ident.ports[41].supports(p.KIND_ACC)


def test_boots_into_safe_state(board):
    board.wait_line(lambda w: w[0] == "event" and w[2:] == ["boot", "power-on"])
    assert all(board.output(port) == 0 for port in range(24))  # every port was written 0, none anything else
    assert board.request(p.Heartbeat()) == p.Error(p.ERR_STALE_SESSION, p.STATE_UNCONFIGURED, board.seq)


def written_until(board, values, done, timeout=2.0):
    """Write ``values`` until a reply satisfies ``done`` (the board sweeps its sensors in its own time);
    the last reply."""
    deadline = time.monotonic() + timeout
    while True:
        reply = board.request(p.Write(values))
        assert isinstance(reply, p.Inputs), reply
        if done(reply) or time.monotonic() > deadline:
            return reply


def test_configure_write_read_round_trip(board):
    ack = board.connect(CONFIG)
    assert ack == p.ConfigureAck(n_outputs=3, n_input_words=5)
    board.command("in 24 1234")
    board.command("in 25 77")
    board.command("in 36 10 65526 256")
    layout = p.input_layout(CONFIG)
    expected = [1234.0, 77.0, 10 / 256, -10 / 256, 1.0]
    reply = written_until(board, (4095, 100, 2048), lambda r: p.input_values(r.words, layout) == expected)
    assert p.input_values(reply.words, layout) == expected
    board.wait_line(lambda w: w[0] == "out" and w[2:] == ["12", "2048"])
    assert board.outputs(0)[-1][1] == 4095
    assert board.outputs(8)[-1][1] == 100
    assert board.request(p.Heartbeat()).state == p.STATE_RUNNING


def test_refused_requests_change_nothing(board):
    assert board.request(p.Write((1,))) == p.Error(p.ERR_NOT_CONFIGURED, 0, board.seq)
    board.connect(CONFIG)
    assert board.request(p.Write((1, 2))) == p.Error(p.ERR_WRITE_COUNT, 3, board.seq)
    assert board.request(p.Write((1, 4096, 2))) == p.Error(p.ERR_VALUE_RANGE, 1, board.seq)
    assert board.output(0) == 0 and board.output(12) == 0
    refused = [
        p.Configure(ports=(p.PortConfig(8, p.KIND_SMA, max_on_ms=2001),)),  # longer than the ceiling
        p.Configure(ports=(p.PortConfig(0, p.KIND_LED), p.PortConfig(30, p.KIND_ACC))),  # no accelerometer on 30
        p.Configure(ports=(p.PortConfig(9, p.KIND_LED), p.PortConfig(9, p.KIND_SMA))),  # one port twice
        p.Configure(ports=(p.PortConfig(0, p.KIND_LED), p.PortConfig(1, p.KIND_SMA))),  # a free port carries no wire
        p.Configure(host_timeout_ms=9),
    ]
    for config, detail in zip(refused, (0, 1, 1, 1, 0xFF)):
        assert board.connect(config) == p.Error(p.ERR_CONFIG_INVALID, detail, board.seq), config
    # a refused configuration ends nothing: the session that runs goes on
    assert isinstance(board.request(p.Write((1, 2, 3))), p.Inputs)


def test_version_mismatch_is_refused_but_identify_answers(board):
    board.connect(CONFIG)
    reply = board.request(p.Write((4095, 0, 0)), version=3)
    assert reply == p.Error(p.ERR_VERSION_MISMATCH, p.PROTOCOL_VERSION, board.seq)
    assert board.output(0) == 0
    ident = board.request(p.IdentifyRequest(), version=7)
    assert isinstance(ident, p.Identify) and ident.protocol_version == p.PROTOCOL_VERSION


def test_bad_frames_are_reported_and_counted(board):
    port = board.link().port
    port.write(b"\x00\x05\x01\x02\x00")  # truncated COBS
    port.write(dict((n, unhex(w)) for n, _, w in rows("bad_frames.txt"))["bad_crc"])
    port.write(p.encode(p.CountersRequest(), 9, board.link().session))
    assert isinstance(board.receive(9), p.Counters)
    errors = [f.message for f in board.unsolicited]
    assert p.Error(p.ERR_BAD_FRAME, 2) in errors and p.Error(p.ERR_BAD_FRAME, 4) in errors
    counters = board.request(p.CountersRequest())
    assert counters.frames_bad == 2


def test_maintenance_counters(board):
    board.connect(CONFIG)
    for level in (4095, 0, 4095, 0, 4095):
        board.request(p.Write((level, 0, level)))
        time.sleep(0.02)
    counters = board.request(p.CountersRequest())
    by_port = {a.port: a for a in counters.actuators}
    assert set(by_port) == {0, 8, 12}
    assert by_port[0].activations == 3 and by_port[12].activations == 3 and by_port[8].activations == 0
    assert 20 <= by_port[0].on_ms <= 2000
    assert by_port[0].kind == p.KIND_LED and by_port[8].kind == p.KIND_SMA
    assert counters.output_faults == 0 and all(a.hold_ms == 0 for a in counters.actuators)


def test_runs_without_a_host_and_answers_later(build_dir):
    proc = subprocess.Popen([str(build_dir / "host" / "sculptor-fw")], stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, text=True)
    try:
        pty = proc.stdout.readline().split("pty=")[1].strip()
        time.sleep(0.5)  # nobody reads the port, stdin is closed
        assert proc.poll() is None
        link = Link(pty)
        try:
            assert isinstance(link.request(p.IdentifyRequest()), p.Identify)
        finally:
            link.close()
    finally:
        proc.kill()
        proc.wait(5)


def test_failed_sensor_reads_are_flagged_and_keep_the_last_value(board):
    board.connect(CONFIG)
    board.command("in 24 900")
    assert written_until(board, (0, 0, 0), lambda r: r.words[0] == 900).words[0] == 900
    board.command("fail 24")
    faulty = written_until(board, (0, 0, 0), lambda r: r.flags & p.FLAG_SENSOR_FAULT)
    assert faulty.flags & p.FLAG_SENSOR_FAULT and faulty.words[0] == 900  # flagged, the last good value kept
    board.command("in 24 901")
    healthy = written_until(board, (0, 0, 0), lambda r: not r.flags & p.FLAG_SENSOR_FAULT and r.words[0] == 901)
    assert not healthy.flags & p.FLAG_SENSOR_FAULT and healthy.words[0] == 901


def test_counters_reset_after_a_wire_is_replaced(board):
    board.connect(CONFIG)
    board.request(p.Write((4095, 0, 4095)))
    board.request(p.Write((0, 0, 0)))
    reply = board.request(p.CountersReset(0))
    by_port = {a.port: a for a in reply.actuators}
    assert by_port[0].activations == 0 and by_port[0].on_ms == 0
    assert by_port[12].activations == 1
    assert board.request(p.CountersReset(30)) == p.Error(p.ERR_VALUE_RANGE, 30, board.seq)
    everything = board.request(p.CountersReset())
    assert all(a.activations == 0 for a in everything.actuators)


def _session(build_dir, store, activations: int) -> None:
    """One show: configure, switch port 0 on and off, then the host goes away."""
    with HostFirmware(build_dir / "host" / "sculptor-fw", ("--store", str(store)), free=FREE) as fw:
        fw.connect(CONFIG)
        for _ in range(activations):
            fw.request(p.Write((4095, 0, 0)))
            last = fw.request(p.Write((0, 0, 0)))
        fw.wait_line(lambda w: w[0] == "event" and w[2] == "safe" and int(w[1]) >= last.board_ms, timeout=5.0)
        time.sleep(0.3)  # the save is written one byte per loop pass


def _counters_after_boot(build_dir, store) -> dict[int, p.ActuatorCounters]:
    with HostFirmware(build_dir / "host" / "sculptor-fw", ("--store", str(store)), free=FREE) as fw:
        return {a.port: a for a in fw.request(p.CountersRequest()).actuators}


def test_counters_survive_power_cycles_and_a_torn_save(build_dir, tmp_path):
    store = tmp_path / "eeprom.bin"
    _session(build_dir, store, 2)  # saved to slot 0
    assert _counters_after_boot(build_dir, store)[0].activations == 2
    _session(build_dir, store, 3)  # 2 + 3, saved to slot 1
    assert _counters_after_boot(build_dir, store)[0].activations == 5
    data = bytearray(store.read_bytes())
    slot = 8 + 24 * 12 + 2
    data[slot + 12] ^= 0xFF  # power cut while slot 1 was written
    store.write_bytes(bytes(data))
    assert _counters_after_boot(build_dir, store)[0].activations == 2
