"""Safety enforced by the board itself: host silence, SMA limits, watchdog.

Timing is read from the board's own millisecond stamps on its `out` lines;
margins are generous because the test machine is shared (2 cores).
"""

from __future__ import annotations

import time

from sculptor.backends.teensy import protocol as p
from tests.firmware.harness import HostFirmware

MARGIN_MS = 150  # scheduling slack on a loaded machine; the limits themselves are exact


def stalled(board, start: int, stop: int) -> int:
    """Milliseconds the host firmware's loop was descheduled within [start, stop].

    The host build logs `event <ms> stall <gap>` for every loop gap over 20 ms;
    a microcontroller has no such gaps, so they are excused, not hidden.
    """
    words = [line.words for line in list(board.lines)]
    return sum(int(w[3]) for w in words if w[0] == "event" and w[2] == "stall" and start <= int(w[1]) <= stop + int(w[3]))


def on_periods(changes: list[tuple[int, int]], end_ms: int) -> list[tuple[int, int]]:
    """(start, end) board-ms spans where an output was non-zero."""
    spans, start = [], None
    for at, value in changes:
        if value and start is None:
            start = at
        elif not value and start is not None:
            spans.append((start, at))
            start = None
    if start is not None:
        spans.append((start, end_ms))
    return spans


def hammer(board, values: tuple[int, ...], seconds: float, every: float = 0.005) -> list[p.Inputs]:
    """A host that commands the same outputs for `seconds`, whatever happens."""
    replies = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        reply = board.request(p.Write(values))
        assert isinstance(reply, p.Inputs), (reply, " | ".join(line.text for line in board.lines if line.words[0] == "event"))
        replies.append(reply)
        time.sleep(every)
    return replies


def test_host_silence_puts_outputs_in_safe_state_within_timeout(board):
    board.request(p.Configure(ports=(p.PortConfig(0, p.KIND_LED), p.PortConfig(12, p.KIND_MOTOR))))
    last = hammer(board, (4095, 4095), 0.3)[-1]
    sent = time.monotonic()
    for port in (0, 12):
        off = board.wait_line(lambda w: w[0] == "out" and w[2:] == [str(port), "0"] and int(w[1]) >= last.board_ms)
        at = int(off.words[1])
        assert 200 <= at - last.board_ms <= 200 + MARGIN_MS + stalled(board, last.board_ms, at), "safe state too early or late"
        assert off.at - sent < 0.2 + 1.5  # and on the host clock, with room for a loaded machine
    assert p.Error(p.ERR_HOST_TIMEOUT) in [f.message for f in board.unsolicited] or _unsolicited_error(board)
    assert board.request(p.Heartbeat()).state == p.STATE_SAFE
    resumed = board.request(p.Write((4095, 0)))
    assert resumed.flags & p.FLAG_TIMED_OUT
    board.wait_line(lambda w: w[0] == "out" and w[2:] == ["0", "4095"] and int(w[1]) >= resumed.board_ms)


def _unsolicited_error(board) -> bool:
    board.request(p.Heartbeat())  # drains frames that arrived before it
    return p.Error(p.ERR_HOST_TIMEOUT) in [f.message for f in board.unsolicited]


def test_host_timeout_is_configurable(board):
    board.request(p.Configure(host_timeout_ms=50, ports=(p.PortConfig(3, p.KIND_LED),)))
    last = hammer(board, (4095,), 0.1)[-1]
    off = board.wait_line(lambda w: w[0] == "out" and w[2:] == ["3", "0"] and int(w[1]) >= last.board_ms)
    at = int(off.words[1])
    assert 50 <= at - last.board_ms <= 50 + MARGIN_MS + stalled(board, last.board_ms, at)


def test_sma_limits_hold_against_a_host_commanding_full_power_forever(board):
    limits = dict(max_on_ms=300, min_cool_ms=600, duty_permille=250, duty_window_ms=4000)
    ports = (p.PortConfig(8, p.KIND_SMA, **limits), p.PortConfig(9, p.KIND_SMA, **limits), p.PortConfig(0, p.KIND_LED))
    # a long host timeout, so a stall of this test process cannot end an on-period early
    board.request(p.Configure(host_timeout_ms=5000, ports=ports))
    replies = hammer(board, (4095, 4095, 1024), 4.6)  # ports 0 (led), 8, 9 in port order
    end = replies[-1].board_ms
    full = on_periods(board.outputs(8), end)
    # full power: on-periods cut at max_on, then at least min_cool off
    assert len(full) >= 3, full
    for start, stop in full[:-1]:
        assert stop - start <= 300 + MARGIN_MS + stalled(board, start, stop), full
    for (_, stop), (start, _) in zip(full, full[1:]):
        assert start - stop >= 600 - 1, full
    # rolling duty cap: at most 25 % of any 4 s window (+ one 250 ms bucket of slack)
    for t0 in range(full[0][0], end - 4000 + 1, 50):
        on = sum(max(0, min(b, t0 + 4000) - max(a, t0)) for a, b in full)
        assert on <= 1000 + 250 + MARGIN_MS + stalled(board, t0, t0 + 4000), (t0, on, full)
    # the duty cap made at least one on-period shorter than max_on or one gap longer than min_cool
    assert any(b - a < 290 for a, b in full[:-1]) or any(s - e > 700 for (_, e), (s, _) in zip(full, full[1:]))
    # quarter power (1024 of 4095) heats four times slower: its first on-period lasts ~1200 ms
    quarter = on_periods(board.outputs(9), end)
    assert 1150 <= quarter[0][1] - quarter[0][0] <= 1200 + MARGIN_MS + stalled(board, *quarter[0]), quarter
    # an LED is not an SMA wire: never limited
    assert [v for _, v in board.outputs(0)] == [0, 4095]
    assert any(r.flags & p.FLAG_LIMITED for r in replies)
    counters = {a.port: a for a in board.request(p.CountersRequest()).actuators}
    assert counters[8].activations == len(full)
    assert counters[8].limit_hits >= len(full) - 1
    assert counters[0].limit_hits == 0


def test_hung_board_is_reset_by_watchdog_into_safe_state(board):
    board.request(p.Configure(ports=(p.PortConfig(0, p.KIND_LED),)))
    board.request(p.Write((4095,)))
    pty = board.pty
    mark = len(board.lines)
    board.command("hang")
    hung = time.monotonic()
    reset = board.wait_line(lambda w: w[0] == "event" and w[2] == "watchdog", timeout=5.0, start=mark)
    ready = board.wait_line(lambda w: w[0] == "ready", timeout=5.0, start=mark)
    board.wait_line(lambda w: w[0] == "event" and w[2:] == ["boot", "watchdog"], timeout=5.0, start=mark)
    assert ready.text == f"ready pty={pty}"  # same port, as a rebooted board on its USB port
    assert reset.at - hung < 3.0  # 100 ms of the spinning loop's CPU time, on a loaded machine
    assert board.outputs(0)[-1][1] == 0
    ident = board.request(p.IdentifyRequest())
    assert ident.reset_cause == p.RESET_WATCHDOG
    assert board.request(p.Heartbeat()).state == p.STATE_UNCONFIGURED


def test_reconfiguring_does_not_cool_a_hot_wire(board):
    config = p.Configure(host_timeout_ms=5000, ports=(p.PortConfig(8, p.KIND_SMA, max_on_ms=200, min_cool_ms=1000),))
    board.request(config)
    hammer(board, (4095,), 0.35)  # on for 200 ms, then cut
    board.request(config)  # a host (or a bug) trying to start afresh
    replies = hammer(board, (4095,), 0.5)
    spans = on_periods(board.outputs(8), replies[-1].board_ms)
    assert len(spans) == 1, spans  # still cooling: no second on-period
    assert all(r.flags & p.FLAG_LIMITED for r in replies)


def test_ports_pinned_as_sma_cannot_be_declared_otherwise(build_dir):
    with HostFirmware(build_dir / "host" / "sculptor-fw", ("--sma-ports", "8,9")) as pinned:
        as_led = p.Configure(ports=(p.PortConfig(0, p.KIND_LED), p.PortConfig(9, p.KIND_LED)))
        assert pinned.request(as_led) == p.Error(p.ERR_CONFIG_INVALID, 1, pinned.seq)
        assert isinstance(pinned.request(p.Configure(ports=(p.PortConfig(9, p.KIND_SMA),))), p.ConfigureAck)


def test_heartbeats_keep_outputs_alive(board):
    # 1 s timeout, a heartbeat every 30 ms for 1.5 s: only a heartbeat can have kept it on
    board.request(p.Configure(host_timeout_ms=1000, ports=(p.PortConfig(0, p.KIND_LED),)))
    board.request(p.Write((4095,)))
    deadline = time.monotonic() + 1.5
    while time.monotonic() < deadline:
        board.request(p.Heartbeat())
        time.sleep(0.03)
    assert [v for _, v in board.outputs(0)] == [0, 4095]
    assert board.request(p.Heartbeat()).state == p.STATE_RUNNING
