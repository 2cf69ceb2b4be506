"""Review of issue 17, host side: the link's resend and the layout check against the simulator's limits."""

from __future__ import annotations

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.layout import board_layouts
from sculptor.backends.teensy.link import FrameLink, configure, identify
from sculptor.backends.teensy.port import open_port
from sculptor.backends.teensy.wiring import check_layout, plan
from tests.firmware.harness import HostFirmware

from .hostfw import board_graph, free_ports


def test_a_damaged_segment_before_the_first_identify_does_not_spoil_the_session(firmware):
    # FrameLink resends a request at once when an unsolicited bad_frame arrives before its reply,
    # assuming every request is idempotent. IDENTIFY_REQ is not (protocol 2): each one hands out a
    # new challenge and revokes the last. Junk ending in 0x00 on the line before the first request
    # makes the board answer bad_frame, then IDENTIFY (challenge C1); the host resends, the board
    # issues C2; the host configures with C1 and is refused bad_challenge. At `sculptor run`'s
    # start (or a poke) that error stops the run: "board ... does not answer".
    graph = board_graph("unused")
    with HostFirmware(firmware, ("--clock", "0"), free=free_ports(graph, "b0")) as fw:
        port = open_port("b0", fw.pty, timeout=0.01)
        try:
            frames = FrameLink("b0", port, 0.2)
            port.write(b"\x11\x22\x33\x00")  # e.g. the tail of a frame an earlier host left half-sent
            identity = identify(frames)
            configure(frames, plan(board_layouts(graph)["b0"]), identity)  # raises BoardRefused(bad_challenge)
        finally:
            port.close()


def test_a_board_layout_with_another_duty_or_window_than_declared_is_not_passed_silently():
    # The simulator limits each wire with its board's *declared* duty and window
    # (sim/board_limits.py); the board with its *stored layout*'s. check_layout compares only the
    # on-time and cool-down, so a board whose layout caps the duty at 10 % over 5 s runs a file that
    # declares (and simulates) 20 % over 20 s without a word: the simulation and the sculpture diverge.
    graph = board_graph("/dev/null")
    wiring = plan(board_layouts(graph)["b0"])
    declared = graph.boards[0].ceilings
    mask = sum(1 << port for port in free_ports(graph, "b0"))
    layout = p.Layout(p.LAYOUT_STORED, mask, declared.max_on_ms, declared.min_cool_ms, 100, 5000)
    assert (layout.duty_permille, layout.window_ms) != (declared.duty_permille, declared.window_ms)
    try:
        warnings = check_layout("b0", wiring, layout)
    except HardwareError:
        return  # refused: fine
    assert any("duty" in w or "window" in w for w in warnings), warnings


def test_the_boards_output_fault_flag_becomes_an_event():
    # docs/hardware.md lists `board` events with condition `output_fault` (a write that did not reach
    # an output: over I2C, a lost "off" leaves a wire powered), but link.FLAG_NOTES maps only limited,
    # timed_out and sensor_fault: INPUTS' output_fault bit is dropped, and a run never records it.
    frames = FrameLink("b0", None, 0.025)  # take_notes touches no port
    assert "output_fault" in frames.take_notes(p.FLAG_OUTPUT_FAULT)
