"""Safety enforced by the board itself, in real time: host silence, the watchdog, a clean shutdown.

Timing is read from the board's own millisecond stamps on its `out` lines;
margins are generous because the test machine is shared (2 cores). The SMA
limits are checked to the millisecond on a fake clock in test_limits.py.
"""

from __future__ import annotations

import subprocess
import time

from sculptor.backends.teensy import protocol as p

MARGIN_MS = 150  # scheduling slack on a loaded machine; the limits themselves are exact


def stalled(board, start: int, stop: int) -> int:
    """Milliseconds the host firmware's loop was descheduled within [start, stop].

    The host build logs `event <ms> stall <gap>` for every loop gap over 20 ms;
    a microcontroller has no such gaps, so they are excused, not hidden.
    """
    words = [line.words for line in list(board.lines)]
    return sum(int(w[3]) for w in words if w[0] == "event" and w[2] == "stall" and start <= int(w[1]) <= stop + int(w[3]))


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
    board.connect(p.Configure(ports=(p.PortConfig(0, p.KIND_LED), p.PortConfig(12, p.KIND_MOTOR))))
    last = hammer(board, (4095, 4095), 0.3)[-1]
    sent = time.monotonic()
    for port in (0, 12):
        off = board.wait_line(lambda w: w[0] == "out" and w[2:] == [str(port), "0"] and int(w[1]) >= last.board_ms)
        at = int(off.words[1])
        assert 200 <= at - last.board_ms <= 200 + MARGIN_MS + stalled(board, last.board_ms, at), "safe state too early or late"
        assert off.at - sent < 0.2 + 1.5  # and on the host clock, with room for a loaded machine
    assert p.Error(p.ERR_HOST_TIMEOUT) in [f.message for f in board.unsolicited] or _unsolicited_error(board)
    # the session is over: its frames are refused, and a new session drives again
    assert board.request(p.Write((4095, 0))) == p.Error(p.ERR_STALE_SESSION, p.STATE_SAFE, board.seq)
    board.connect(p.Configure(ports=(p.PortConfig(0, p.KIND_LED), p.PortConfig(12, p.KIND_MOTOR))))
    resumed = board.request(p.Write((4095, 0)))
    assert isinstance(resumed, p.Inputs)
    board.wait_line(lambda w: w[0] == "out" and w[2:] == ["0", "4095"] and int(w[1]) >= resumed.board_ms)


def _unsolicited_error(board) -> bool:
    board.request(p.LayoutRequest())  # drains frames that arrived before it
    return p.Error(p.ERR_HOST_TIMEOUT) in [f.message for f in board.unsolicited]


def test_host_timeout_is_configurable(board):
    board.connect(p.Configure(host_timeout_ms=50, ports=(p.PortConfig(3, p.KIND_LED),)))
    last = hammer(board, (4095,), 0.1)[-1]
    off = board.wait_line(lambda w: w[0] == "out" and w[2:] == ["3", "0"] and int(w[1]) >= last.board_ms)
    at = int(off.words[1])
    assert 50 <= at - last.board_ms <= 50 + MARGIN_MS + stalled(board, last.board_ms, at)


def test_hung_board_is_reset_by_watchdog_into_safe_state(board):
    board.connect(p.Configure(ports=(p.PortConfig(0, p.KIND_LED),)))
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
    assert board.output(0) == 0
    ident = board.request(p.IdentifyRequest())
    assert ident.reset_cause == p.RESET_WATCHDOG
    assert board.request(p.Heartbeat()) == p.Error(p.ERR_STALE_SESSION, p.STATE_UNCONFIGURED, board.seq)
    # the rebooted board holds its limited ports: it cannot know how hot their wires were
    held = {a.port: a.hold_ms for a in board.request(p.CountersRequest()).actuators}
    assert held[8] > 19000 and held.get(0, 0) == 0


def test_heartbeats_keep_outputs_alive(board):
    # 1 s timeout, a heartbeat every 30 ms for 1.5 s: only a heartbeat can have kept it on
    board.connect(p.Configure(host_timeout_ms=1000, ports=(p.PortConfig(0, p.KIND_LED),)))
    board.request(p.Write((4095,)))
    deadline = time.monotonic() + 1.5
    while time.monotonic() < deadline:
        board.request(p.Heartbeat())
        time.sleep(0.03)
    assert [v for _, v in board.outputs(0)] == [0, 4095]
    assert board.request(p.Heartbeat()).state == p.STATE_RUNNING


def test_the_sanitizer_build_quits_clean_every_time(build_dir):
    # defect 10: the detached watchdog thread used the destroyed HostHal (invalid-vptr in 2 of 5 runs)
    for _ in range(8):
        done = subprocess.run([str(build_dir / "asan" / "sculptor-fw"), "--quiet"], input="quit\n", text=True,
                              capture_output=True, timeout=30)
        assert done.returncode == 0 and done.stderr == "", done.stderr[-2000:]
