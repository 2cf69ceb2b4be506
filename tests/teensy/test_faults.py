"""Fault injection between the backend and the host firmware, through the pty proxy.

Stated thresholds: the host never raises, never takes a corrupted frame
(every reading it accepts carries exactly the inputs the board was given and
every value the board drove is one the host commanded, or 0), and is
exchanging again within 1 s of the link coming back. While the link is only
noisy, no stretch without a fresh reading lasts that long either: the share
of fresh readings is not a threshold, since a loaded machine turns more
damaged replies into reconnections, whose exchanges are all stale.
"""

import time

import pytest

from sculptor.backends.teensy.backend import TeensyBackend
from sculptor.backends.teensy.session import LinkOptions

from tests.firmware.harness import on_periods

from .faultproxy import FaultProxy
from .hostfw import board_graph

LED_PORT, IR_PORT, ALS_PORT = 0, 24, 25
LEVELS = (0.25, 0.5, 0.75)
VALUES = {0, 1024, 2048, 3071}  # the 12-bit values of LEVELS, and the safe state
RECOVERY = 1.0


@pytest.fixture
def rig(board, tmp_path):
    proxy = FaultProxy(board.pty, tmp_path / "b0", seed=11)
    board.set_input(IR_PORT, 1234)
    board.set_input(ALS_PORT, 777)
    backend = TeensyBackend(LinkOptions(reply_timeout=0.05))
    try:
        backend.start(board_graph(str(proxy.link)), seed=0)
        yield board, proxy, backend
    finally:
        backend.close()
        proxy.close()


def drive(backend, seconds, rate=200.0, start=0.0):
    """Exchange at ``rate`` Hz for ``seconds``, cycling the LED through LEVELS; returns the readings."""
    readings, t0, k = [], time.monotonic(), 0
    while time.monotonic() - t0 < seconds:
        level = LEVELS[k % len(LEVELS)]
        readings.append((time.monotonic(), level, backend.exchange("b0", {"b0.led": level}, start + k / rate)))
        k += 1
        time.sleep(1 / rate)
    return readings


def recovery_time(backend, since):
    """Seconds from ``since`` until an exchange is fresh again (inf if not within 3 s)."""
    while time.monotonic() - since < 3.0:
        if not backend.exchange("b0", {"b0.led": 0.5}, 0.0).stale:
            return time.monotonic() - since
        time.sleep(0.005)
    return float("inf")


def longest_outage(readings, since):
    """Longest wall time in seconds without a fresh reading, from ``since`` to the last reading."""
    fresh = [t for t, _, r in readings if not r.stale]
    edges = [since, *fresh, readings[-1][0]]
    return max(b - a for a, b in zip(edges, edges[1:]))


def assert_clean(readings, board):
    """Every fresh reading carries the board's inputs; the board drove only commanded values."""
    for r in (r for _, _, r in readings if not r.stale):
        assert r.values["b0.ir"] == 1234.0 and r.values["b0.als"] == 777.0, r.values
    assert board.values_seen(LED_PORT) <= VALUES, board.values_seen(LED_PORT)


def test_noisy_link_never_yields_a_corrupted_reading(rig):
    board, proxy, backend = rig
    proxy.set_faults("both", drop=0.003, corrupt=0.003, duplicate=0.003, reorder=0.05)
    up, down = proxy.to_board.counts, proxy.to_host.counts
    readings, t0 = [], time.monotonic()
    while time.monotonic() - t0 < 8.0 and (up.corrupted + down.corrupted < 10 or up.dropped + down.dropped < 10):
        readings += drive(backend, 0.5)  # until the link really was bad, however slow the machine
    assert up.corrupted + down.corrupted >= 10 and up.dropped + down.dropped >= 10
    assert_clean(readings, board)
    assert longest_outage(readings, t0) < RECOVERY  # and exchanges kept getting through
    assert backend.health()["b0"].misses > 0 and backend.health()["b0"].rejected > 0
    proxy.clear()
    assert recovery_time(backend, time.monotonic()) < RECOVERY


def test_unplug_marks_stale_goes_safe_and_replug_recovers_within_a_second(rig):
    board, proxy, backend = rig
    drive(backend, 0.2)
    backend.exchange("b0", {"b0.led": 0.75}, 1.0)
    assert board.wait_for(lambda: board.output(LED_PORT) == 3071)
    proxy.unplug()
    readings = drive(backend, 0.5, start=2.0)
    assert readings[-1][2].stale
    events = [e for _, _, r in readings for e in r.events]
    assert any(e.kind == "stale" and e.source == "b0" for e in events)
    assert board.wait_for(lambda: board.output(LED_PORT) == 0, timeout=0.5)  # the board's own timeout
    proxy.replug()
    assert recovery_time(backend, time.monotonic()) < RECOVERY
    backend.exchange("b0", {"b0.led": 0.75}, 3.0)
    assert board.wait_for(lambda: board.output(LED_PORT) == 3071)
    later = drive(backend, 0.1, start=4.0)
    assert any(e.kind == "reconnect" for _, _, r in later for e in r.events) or backend.health()["b0"].connects == 2


def test_silent_link_is_detected_and_recovers(rig):
    board, proxy, backend = rig
    proxy.set_faults("both", drop=1.0)
    session, readings, since = backend._boards["b0"].session, [], time.monotonic()
    while session.connected and time.monotonic() - since < 5.0:  # three replies missed, however slow the machine
        readings += drive(backend, 0.1)
    assert readings[-1][2].stale and not session.connected
    proxy.clear()
    assert recovery_time(backend, time.monotonic()) < RECOVERY
    assert_clean(readings, board)


def test_late_replies_are_never_matched_to_later_requests(rig):
    board, proxy, backend = rig
    proxy.set_faults("to_host", delay=0.02, reorder=0.3, reorder_delay=0.06)  # 20 ms: in time; 80 ms: late
    readings, since = [], time.monotonic()
    mixed = lambda: {r.stale for _, _, r in readings} == {True, False}
    while not mixed() and time.monotonic() - since < 10.0:  # a loaded machine makes more replies late
        readings += drive(backend, 0.5, rate=100.0)
    assert_clean(readings, board)
    assert mixed()  # some replies came too late, and some in time
    proxy.clear()
    assert recovery_time(backend, time.monotonic()) < RECOVERY


def test_a_hung_board_reboots_and_is_configured_again(rig):
    board, proxy, backend = rig
    backend.exchange("b0", {"b0.led": 0.75}, 0.0)
    assert board.wait_for(lambda: board.output(LED_PORT) == 3071)
    mark = len(board.lines)
    board.command("hang")
    rebooted = lambda: any(ln.words[:1] == ["ready"] for ln in board.lines[mark:])  # the re-executed firmware is up
    since = time.monotonic()
    while not rebooted() and time.monotonic() - since < 10.0:
        drive(backend, 0.02)  # the runtime goes on exchanging with the hung board
    assert rebooted(), "the hung board never rebooted"
    assert recovery_time(backend, time.monotonic()) < RECOVERY
    backend.exchange("b0", {"b0.led": 0.75}, 1.0)
    assert board.wait_for(lambda: board.output(LED_PORT) == 3071)


def test_another_board_in_its_place_is_refused_until_the_right_one_is_back(rig, boards):
    board, proxy, backend = rig
    stranger = boards[1]  # answers as "b1"
    backend.exchange("b0", {"b0.led": 0.75}, 0.0)
    proxy.unplug()
    proxy.replug(stranger.pty)
    readings = drive(backend, 0.6)
    assert readings[-1][2].stale
    faults = [e for _, _, r in readings for e in r.events if e.kind == "fault"]
    assert any("now answers as 'b1'" in e.detail["reason"] for e in faults)
    assert stranger.values_seen(LED_PORT) <= {0}  # the stranger was never driven
    proxy.unplug()
    proxy.replug(board.pty)
    assert recovery_time(backend, time.monotonic()) < RECOVERY


def test_delayed_writes_never_drive_an_output_after_the_board_went_safe(rig):
    # defect 7: with 300 ms of delay towards the board, it went safe and was re-driven 122 ms later
    board, proxy, backend = rig
    proxy.set_faults("to_board", delay=0.3)
    since = time.monotonic()
    while "safe" not in " ".join(board.events()) and time.monotonic() - since < 10.0:
        drive(backend, 0.5)
    drive(backend, 1.0)
    proxy.clear()
    assert recovery_time(backend, time.monotonic()) < RECOVERY
    # between the board's safe state and the next session it started, no output was driven
    safe = False
    for words in board.words():
        if words[:1] == ["event"] and words[2] in ("safe", "session"):
            safe = words[2] == "safe"
        elif words[:1] == ["out"] and safe:
            assert words[3] == "0", words
    assert "safe" in " ".join(board.events())


def test_a_reset_in_the_middle_of_an_on_period_does_not_give_the_wire_more(firmware):
    # defect 2: through `sculptor run`, one on-period got 1,023 ms before and 1,761 ms after a reset
    import dataclasses

    from sculptor.graph import SmaLimits
    from sculptor.safety.ceilings import Ceilings

    from .hostfw import start_board

    ceilings = Ceilings(300, 1000, 333, 1000)  # 300 ms on; after a reset, held 1 s
    board = start_board(firmware, "b0", args=("--ceilings", "300,1000,333,1000"))
    backend = TeensyBackend(LinkOptions(reply_timeout=0.05))
    try:
        graph = board_graph(board.pty)
        sma = dataclasses.replace(graph.devices[1], sma=SmaLimits(0.3, 1.0, 1.0, 0.5))
        graph = dataclasses.replace(graph, devices=(graph.devices[0], sma, *graph.devices[2:]),
                                    boards=(dataclasses.replace(graph.boards[0], ceilings=ceilings),))
        backend.start(graph, seed=0)
        full = lambda seconds: [backend.exchange("b0", {"b0.sma": 1.0}, 0.0) for _ in range(int(seconds / 0.005))
                                if time.sleep(0.005) is None]
        while not any(v for _, v in board.outputs(8)):
            full(0.01)
        full(0.15)  # half-way through its first on-period ...
        mark = len(board.lines)
        board.command("reset watchdog")  # ... the board resets; the host reconnects and asks for full power again
        board.wait_line(lambda w: w[:3] == ["event", "0", "boot"] or w[2:] == ["boot", "watchdog"], 5.0, start=mark)
        full(2.5)
    finally:
        backend.close()
        board.stop()
    lines = board.words()
    boot = next(i for i, w in enumerate(lines) if i >= mark and w[:1] == ["ready"])  # the board's second life
    before = [(int(w[1]), int(w[3])) for w in lines[:boot] if w[0] == "out" and w[2] == "8"]
    after = [(int(w[1]), int(w[3])) for w in lines[boot:] if w[0] == "out" and w[2] == "8"]
    reset_at = next(int(w[1]) for w in lines[mark:boot] if w[:1] == ["event"] and w[2] == "watchdog")  # old clock
    spans_before = on_periods(before, reset_at)
    spans_after = on_periods(after, 10**9)
    assert spans_before and spans_after and spans_before[-1][1] == reset_at  # on when the board reset
    # (the host build's loop sleeps up to 1 ms between passes: a period may touch a millisecond more in real time)
    assert all(0 <= b - a + 1 <= 300 + 2 for a, b in spans_before + spans_after), (spans_before, spans_after)
    assert spans_after[0][0] >= 1000  # nothing until the hold after the reset is over
