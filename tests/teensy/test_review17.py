"""Review of issue 17, host side: the link's resend and the layout check against the simulator's limits."""

from __future__ import annotations

from sculptor.backends.teensy.layout import board_layouts
from sculptor.backends.teensy.link import FrameLink, configure, identify
from sculptor.backends.teensy.port import open_port
from sculptor.backends.teensy.wiring import plan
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
