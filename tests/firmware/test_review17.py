"""Review of issue 17: ways the board's SMA limits can still be walked around (host firmware, fake clock).

Each test states a safety property the board claims (docs/firmware.md,
"SMA limits"; docs/protocol.md, "Sessions") and fails while the board
breaks it.
"""

from __future__ import annotations

import dataclasses

import pytest

from sculptor.backends.teensy import protocol as p
from tests.firmware.harness import on_periods
from tests.firmware.test_limits import D, FULL, config, drive, fake_board, rests, touched


def test_a_host_without_a_session_cannot_lift_the_limits_of_a_port_the_build_limits(build_dir):
    # LAYOUT_SET needs no IDENTIFY, no challenge and no session: any frame with a valid CRC, from any
    # program that can open the port (or a late one of an earlier link) rewrites which ports are limited,
    # and the stored layout outlives every reset. Here a host that never configured anything frees
    # every port of a board whose build limits them all, calls the wire an LED and holds it on for 10 s.
    with fake_board(build_dir, free=()) as board:
        board.request(p.LayoutSet(0, (1 << 24) - 1, 2000, 8000, 200, 20000), session=0x5555)
        board.tick(10)
        board.connect(config(p.PortConfig(8, p.KIND_LED)))
        end = drive(board, (FULL,), 10000)
        spans = on_periods(board.outputs(8), end)
        assert spans and max(touched(s) for s in spans) <= D.max_on_ms, spans


def test_an_off_that_did_not_reach_the_output_earns_no_cool_down(build_dir):
    # A port whose "off" write fails stays on (a PCA9685 channel without the OE line wired; the host
    # build has no such port, so a native port stands in: its writes fail with `outfail` and the
    # simulated OE does not cover it). The limiter counts the cool-down from the cut it decided, not
    # from the moment the output really went off: the wire, on for 4.8 s, rested 5.2 s and was
    # driven again, where even the cut's own 2 s owe 8 s.
    with fake_board(build_dir, free=()) as board:
        board.connect(config(p.PortConfig(4, p.KIND_SMA)))
        drive(board, (FULL,), 1980)
        board.command("outfail 4 6000")  # the next 6,000 writes fail: 3 s of two passes per ms
        end = drive(board, (FULL,), 30000)  # long enough for the rest 4.8 s on really owe (19.2 s)
        spans = on_periods(board.outputs(4), end)
        assert len(spans) >= 2 and touched(spans[0]) > D.max_on_ms  # the failed cut (the board cannot help it)
        assert rests(spans)[0] >= max(D.min_cool_ms, D.cool_ms(touched(spans[0]) * FULL)), (spans, rests(spans))


@pytest.mark.parametrize("layout", [
    (0, 0, 500, 2000, 100, 2000),     # stricter everywhere, and another window: the port is re-held for 2 s
    (0, 0, 2000, 60000, 200, 20000),  # the same window, 7.5 times the cool-down per on-time
])
def test_a_stricter_layout_never_lets_a_hot_wire_back_on_sooner(build_dir, layout):
    # After a show cut a wire at 2 s of full power (8 s of rest owed), a technician writes a stricter
    # layout. With another window the port is reset to the new layout's boot hold (2 s), which forgets
    # the 8 s still owed; with the same window the old rest is kept but not rescaled to the new
    # ratio. Either way the wire is back on sooner than either layout allows after 2 s on.
    _, _, max_on, cool, _, _ = layout
    with fake_board(build_dir, free=()) as board:
        board.connect(config(p.PortConfig(8, p.KIND_SMA), timeout=200))
        drive(board, (FULL,), 2100)
        board.tick(250)  # the host goes silent: the session ends, so the layout may change
        assert isinstance(board.set_layout(p.LayoutSet(*layout)), p.Layout)
        board.tick(10)
        board.connect(config(p.PortConfig(8, p.KIND_SMA), timeout=5000))
        end = drive(board, (FULL,), 64000, every=50)
        spans = on_periods(board.outputs(8), end)
        heat = touched(spans[0]) * FULL
        owed = max(D.cool_ms(heat), -(-heat * cool // (max_on * FULL)))
        assert len(spans) == 1 or rests(spans)[0] >= owed, (spans[:3], owed)


def test_a_torn_layout_write_never_frees_a_port_the_stored_layout_limited(build_dir, tmp_path):
    # The layout has one CRC-checked slot (EEPROM 1024-1043), rewritten in place one byte per pass;
    # a power cut mid-write leaves a slot that fails its check, and the board falls back to its
    # *build* default. A build that frees ports 0-7 (LEDs) on a board whose stored layout limits
    # port 4 (a wire was fitted there) thus loses the limit on port 4 with a torn rewrite.
    store = tmp_path / "eeprom.bin"
    with fake_board(build_dir, "--store", str(store), free=tuple(range(8))) as board:
        assert board.set_layout(p.LayoutSet(0, 0, 2000, 8000, 200, 20000)).free_mask == 0  # every port limited
        board.tick(100)
    image = bytearray(store.read_bytes())
    image[1024 + 8] ^= 0xFF  # a rewrite (say, of max_on_ms) cut by a power failure half-way
    store.write_bytes(bytes(image))
    with fake_board(build_dir, "--store", str(store), free=tuple(range(8)), cold=False) as board:
        board.tick(D.boot_hold_ms)
        board.connect(config(p.PortConfig(4, p.KIND_LED)))
        end = drive(board, (FULL,), 6000)
        spans = on_periods(board.outputs(4), end)
        assert spans and max(touched(s) for s in spans) <= D.max_on_ms, (board.request(p.LayoutRequest()), spans)
        # and the board says so, so `sculptor devices` and `layout show` can tell the user to rewrite it
        assert board.request(p.LayoutRequest()) == p.Layout(p.LAYOUT_DAMAGED, 0, *dataclasses.astuple(D))
