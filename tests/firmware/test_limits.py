"""The board's own SMA limits, to the millisecond: the host firmware on a fake clock (``--clock``).

Each test stands for a way the limits were walked around before protocol 2
(issue 17): the board not knowing which ports carry wires, a reset
forgetting the heat, the clock's wraps, a host loosening the ceilings, the
duty window's accounting, writes after the safe state, failed writes. The
board's clock moves only when a test ticks it, so every figure is exact.
"""

from __future__ import annotations

import contextlib
from dataclasses import replace

import pytest

from sculptor.backends.teensy import protocol as p
from sculptor.safety.ceilings import DEFAULT_CEILINGS
from tests.firmware.conftest import FREE
from tests.firmware.harness import HostFirmware, on_periods

FULL = p.MAX_VALUE
D = DEFAULT_CEILINGS  # 2 s on, 8 s cool-down per 2 s, 20 % over 20 s, 20 s hold after a reset


@contextlib.contextmanager
def fake_board(build_dir, *args: str, start: int = 0, free=FREE, cold=True, binary="host"):
    """A board on a fake clock starting at ``start`` ms."""
    with HostFirmware(build_dir / binary / "sculptor-fw", ("--clock", str(start), *args), free=free, cold=cold) as fw:
        yield fw


def drive(board, values: tuple[int, ...], ms: int, every: int = 20) -> int:
    """A host writing ``values`` every ``every`` ms for ``ms`` ms of board time; the clock at the end."""
    now = None
    for _ in range(ms // every):
        reply = board.request(p.Write(values))
        assert isinstance(reply, p.Inputs), reply
        now = board.tick(every)
    return now


def touched(span: tuple[int, int]) -> int:
    """Milliseconds of the board clock an on-period touched: from the one it turned on in to the one it turned off in."""
    return span[1] - span[0] + 1


def rests(spans: list[tuple[int, int]]) -> list[int]:
    """Whole milliseconds off between consecutive on-periods."""
    return [b[0] - a[1] - 1 for a, b in zip(spans, spans[1:])]


def config(*ports: p.PortConfig, timeout: int = 5000) -> p.Configure:
    return p.Configure(host_timeout_ms=timeout, ports=ports)


def max_window_on(spans: list[tuple[int, int]], window: int) -> int:
    """The most milliseconds of on-periods (of a full-power output) any ``window`` ms of the clock touched."""
    edges = sorted({a for a, _ in spans} | {b + 1 - window for _, b in spans})
    return max((sum(max(0, min(b + 1, t + window) - max(a, t)) for a, b in spans) for t in edges), default=0)


def test_every_output_port_is_limited_unless_the_board_layout_frees_it(build_dir):
    # defect 1: a host calling port 8 an LED got 6 s of full power on a wire
    with fake_board(build_dir, free=()) as board:
        board.connect(config(p.PortConfig(3, p.KIND_LED), p.PortConfig(8, p.KIND_LED)))
        end = drive(board, (FULL, FULL), 6000)
        for port in (3, 8):
            spans = on_periods(board.outputs(port), end)
            assert len(spans) == 1 and touched(spans[0]) == D.max_on_ms, (port, spans)


def test_a_port_the_layout_frees_is_not_limited_and_carries_no_wire(build_dir):
    with fake_board(build_dir) as board:
        assert board.connect(config(p.PortConfig(3, p.KIND_SMA))) == p.Error(p.ERR_CONFIG_INVALID, 0, board.seq)
        board.connect(config(p.PortConfig(3, p.KIND_LED)))
        end = drive(board, (FULL,), 6000)
        assert on_periods(board.outputs(3), end) == [(board.outputs(3)[1][0], end)]  # on from the first write on


def test_after_any_reset_every_limited_port_waits_out_the_hold(build_dir):
    # defect 2: a reset 628 ms into an 8 s cool-down gave full power again ~900 ms after the cut
    with fake_board(build_dir) as board:
        board.connect(config(p.PortConfig(8, p.KIND_SMA)))
        end = drive(board, (FULL,), 2600)
        [(on, off)] = on_periods(board.outputs(8), end)
        assert touched((on, off)) == D.max_on_ms
        reset_at = board.tick(off + 628 - end)
        mark = len(board.lines)
        board.command(f"reset watchdog {reset_at}")
        board.wait_line(lambda w: w[0] == "event" and w[2:] == ["boot", "watchdog"], start=mark)
        board.link().close()
        board._link = None  # the board rebooted on the same pty: a new host link
        assert board.request(p.IdentifyRequest()).reset_cause == p.RESET_WATCHDOG
        board.connect(config(p.PortConfig(8, p.KIND_SMA)))
        end = drive(board, (FULL,), D.boot_hold_ms + 3000)
        after = on_periods([c for c in board.outputs(8) if c[0] >= reset_at], end)
        assert after and after[0][0] - reset_at >= D.boot_hold_ms, after
        assert all(touched(span) <= D.max_on_ms for span in after)


@pytest.mark.parametrize("start", [2**31 - 3000, 2**32 - 3000])
def test_the_limits_hold_across_the_wraps_of_the_board_clock(build_dir, start):
    # defect 3 at the board level: cut, cool-down and the next on-period across 2^31 and 2^32 ms
    with fake_board(build_dir, start=start) as board:
        board.connect(config(p.PortConfig(8, p.KIND_SMA)))
        end = drive(board, (FULL,), 2 * (D.max_on_ms + D.min_cool_ms) + 1000)
        spans = on_periods(board.outputs(8), end)
        unwrapped = [((a - start) % 2**32, (b - start) % 2**32) for a, b in spans]
        assert len(unwrapped) == 2, unwrapped
        assert all(touched(span) == D.max_on_ms for span in unwrapped)
        assert rests(unwrapped) == [D.min_cool_ms]  # the full cool-down, and no lock-out


def test_a_host_may_tighten_the_limits_but_never_loosen_them(build_dir):
    # defect 4: CONFIGURE 5000/500/500/65535 gave 30 s on in 33 s
    with fake_board(build_dir) as board:
        looser = [p.PortConfig(8, p.KIND_SMA, 5000, 500, 500), p.PortConfig(8, p.KIND_SMA, 1000, 3999),
                  p.PortConfig(8, p.KIND_SMA, duty_permille=201)]
        for entry in looser:
            assert board.connect(config(entry)) == p.Error(p.ERR_CONFIG_INVALID, 0, board.seq), entry
        board.connect(config(p.PortConfig(8, p.KIND_SMA, 1000, 6000)))
        end = drive(board, (FULL,), 9000)
        spans = on_periods(board.outputs(8), end)
        assert [touched(span) for span in spans] == [1000, 1000]
        assert rests(spans) == [6000]


def test_short_pulses_owe_their_cool_down_rounded_up(build_dir):
    # defect 4: 1 ms pulses got 0 ms of cool-down (500 x 1 / 5000 rounded down)
    with fake_board(build_dir) as board:
        board.connect(config(p.PortConfig(8, p.KIND_SMA)))
        for _ in range(100):  # a host toggling every millisecond
            board.request(p.Write((FULL,)))
            board.tick(1)
            board.request(p.Write((0,)))
            end = board.tick(1)
        spans = on_periods(board.outputs(8), end)
        owed = D.cool_ms(2 * FULL)  # a pulse touches 2 ms of the clock, so it owes 8 ms
        assert owed == 8 and len(spans) >= 15
        assert all(touched(span) == 2 for span in spans)
        assert all(rest >= owed for rest in rests(spans))


def test_the_duty_cap_is_a_cap(build_dir):
    # defect 5: 2,057 ms in a 10 s window against a 2,000 ms cap (16-bucket accounting)
    with fake_board(build_dir, "--ceilings", "2000,4000,200,10000") as board:
        board.connect(config(p.PortConfig(8, p.KIND_SMA)))
        end = drive(board, (FULL,), 60000, every=25)
        spans = on_periods(board.outputs(8), end)
        assert len(spans) >= 5
        assert max_window_on(spans, 10000) <= 2000


def test_once_safe_the_board_stays_safe_until_a_new_session(build_dir):
    # defect 7: delayed WRITEs re-drove outputs after the safe state
    with fake_board(build_dir) as board:
        board.connect(config(p.PortConfig(3, p.KIND_LED), timeout=200))
        board.request(p.Write((FULL,)))
        board.tick(250)
        assert board.output(3) == 0 and "safe" in " ".join(board.events())
        late = board.request(p.Write((FULL,)))  # a WRITE of the session that timed out
        assert late == p.Error(p.ERR_STALE_SESSION, p.STATE_SAFE, board.seq)
        assert board.request(p.Heartbeat()) == p.Error(p.ERR_STALE_SESSION, p.STATE_SAFE, board.seq)
        board.tick(10)
        assert board.output(3) == 0
        board.connect(config(p.PortConfig(3, p.KIND_LED), timeout=200))  # a fresh session
        board.request(p.Write((FULL,)))
        board.tick(1)
        assert board.output(3) == FULL


def test_only_frames_of_the_current_session_keep_the_host_alive(build_dir):
    # defect 7: identify attempts reset the host-silence timer
    with fake_board(build_dir) as board:
        board.connect(config(p.PortConfig(3, p.KIND_LED), timeout=200))
        for _ in range(10):  # the current session's own frames keep it alive
            board.request(p.LayoutRequest())
            board.tick(100)
        last = board.request(p.Write((FULL,))).board_ms
        assert last == 1000 and board.output(3) == FULL
        for _ in range(10):  # an identify, or any frame of another session, does not
            board.request(p.IdentifyRequest())
            board.request(p.LayoutRequest(), session=0x1234)
            board.request(p.CountersRequest(), session=0x1234)
            board.tick(25)
        [off] = [at for at, value in board.outputs(3) if at > last and value == 0]
        assert off - last == 201  # silent for more than 200 ms: the first pass after it


def test_a_configure_must_answer_the_latest_identify(build_dir):
    # a CONFIGURE delayed from an earlier link cannot start a session
    with fake_board(build_dir) as board:
        old = board.request(p.IdentifyRequest())
        board.request(p.IdentifyRequest())
        stale = p.Configure(old.challenge, 5000, 0, (p.PortConfig(3, p.KIND_LED),))
        assert board.request(stale) == p.Error(p.ERR_BAD_CHALLENGE, 0, board.seq)
        fresh = board.request(p.IdentifyRequest()).challenge
        assert isinstance(board.request(p.Configure(fresh, 5000, 0, (p.PortConfig(3, p.KIND_LED),))), p.ConfigureAck)
        # a challenge answers once: the same CONFIGURE again (a duplicate on the line) starts nothing
        assert board.request(p.Configure(fresh, 5000, 0, ())) == p.Error(p.ERR_BAD_CHALLENGE, 0, board.seq)


def _switch_off_with_failing_writes(board, port: int) -> p.Message:
    """Drive ``port`` and PCA9685 port 13 at full power, then switch ``port`` off while its next 3 writes
    fail; the reply to that WRITE."""
    board.connect(config(p.PortConfig(port, p.KIND_LED), p.PortConfig(13, p.KIND_LED)))
    board.request(p.Write((FULL, FULL)))
    board.tick(5)
    board.command(f"outfail {port} 3")
    reply = board.request(p.Write((0, FULL)))
    board.tick(5)
    return reply


def test_a_failed_write_is_retried_reported_and_switches_the_outputs_off(build_dir):
    # defect 11: a lost "off" over I2C was never retried
    with fake_board(build_dir) as board:
        reply = _switch_off_with_failing_writes(board, 12)
        assert board.output(12) == 0 and board.output(13) == FULL
        events = board.events()
        assert "output_fault 12" in events and "outputs_disabled 12" in events and "outputs_enabled 0" in events
        # while the write failed the output-enable held every PCA9685 port off, 13 too
        assert (board.outputs(13)[-2][1], board.outputs(13)[-1][1]) == (0, FULL)
        flags = reply.flags | board.request(p.Write((0, FULL))).flags
        assert flags & p.FLAG_OUTPUT_FAULT
        assert board.request(p.CountersRequest()).output_faults == 1


def test_the_layout_is_stored_refused_while_running_and_holds_new_limited_ports(build_dir, tmp_path):
    store = tmp_path / "eeprom.bin"
    with fake_board(build_dir, "--store", str(store)) as board:
        assert board.request(p.LayoutRequest()).source == p.LAYOUT_BUILD
        board.connect(config(p.PortConfig(3, p.KIND_LED)))
        layout = p.LayoutSet(0, 0b1111, 1500, 6000, 150, 12000)
        assert board.set_layout(layout) == p.Error(p.ERR_SESSION_RUNNING, 0, board.seq)
        board.tick(5100)  # the host timeout ends the session
        assert board.set_layout(p.LayoutSet(0, 0b1111, 6000, 6000, 150, 12000)) == p.Error(p.ERR_CONFIG_INVALID, 0xFF, board.seq)
        stored = board.set_layout(layout)
        set_at = board.tick(0)
        assert stored == p.Layout(p.LAYOUT_STORED, 0b1111, 1500, 6000, 150, 12000)
        board.tick(100)  # the slot is written one byte per pass
        board.connect(config(p.PortConfig(4, p.KIND_LED)))  # port 4 was free; now it is limited and may be hot
        end = drive(board, (FULL,), 13000)
        [(on, _)] = on_periods(board.outputs(4), end)
        assert on - set_at == 12000  # held for max(cool-down, window) of the new layout
    with fake_board(build_dir, "--store", str(store)) as again:  # a power cycle: the layout is the stored one
        assert again.request(p.LayoutRequest()) == p.Layout(p.LAYOUT_STORED, 0b1111, 1500, 6000, 150, 12000)
        assert again.set_layout(p.LayoutSet(1)).source == p.LAYOUT_BUILD


def test_a_layout_changes_only_with_the_challenge_of_the_latest_identify_once(build_dir):
    # review 17, finding 1: LAYOUT_SET needed no challenge, so any program (or a late frame) freed ports
    with fake_board(build_dir, free=()) as board:
        free_all = p.LayoutSet(0, (1 << 24) - 1, 2000, 8000, 200, 20000)
        assert board.request(free_all) == p.Error(p.ERR_BAD_CHALLENGE, 0, board.seq)  # no identify at all
        old = board.challenge()
        board.challenge()  # another host identifies: the first challenge is dead
        assert board.request(replace(free_all, challenge=old)) == p.Error(p.ERR_BAD_CHALLENGE, 0, board.seq)
        fresh = board.challenge()
        assert board.request(replace(free_all, challenge=fresh)).source == p.LAYOUT_STORED
        # single use: the same frame again (a duplicate, a replay) changes nothing
        erase = p.LayoutSet(1, challenge=fresh)
        assert board.request(erase) == p.Error(p.ERR_BAD_CHALLENGE, 0, board.seq)
        assert board.request(p.LayoutRequest()).free_mask == (1 << 24) - 1


def test_a_failed_write_on_a_port_the_output_enable_does_not_switch_leaves_it_enabled(build_dir):
    # review 17: the simulated output-enable claimed to switch the native ports too
    with fake_board(build_dir) as board:
        _switch_off_with_failing_writes(board, 3)
        assert board.output(3) == 0 and "output_fault 3" in board.events()
        assert not [e for e in board.events() if e.startswith("outputs_disabled")]
        assert board.outputs(13)[-1][1] == FULL and len(board.outputs(13)) == 2  # never switched off


def test_a_refused_write_does_not_keep_the_session_alive(build_dir):
    # review 17: a WRITE with the wrong count reset the host-silence timer, so a confused host kept stale outputs on
    with fake_board(build_dir) as board:
        board.connect(config(p.PortConfig(3, p.KIND_LED), timeout=200))
        last = board.request(p.Write((FULL,))).board_ms
        for _ in range(5):
            board.request(p.Write((FULL, FULL)))  # refused (write_count), then stale_session once the session ended
            board.tick(50)
        [off] = [at for at, value in board.outputs(3) if at > last and value == 0]
        assert off - last == 201  # silent for more than 200 ms, as if the refused WRITEs were not there
