"""Review of issue 17, compiler side: E313's arithmetic at the extremes."""

from __future__ import annotations

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.layout import board_layouts
from sculptor.backends.teensy.wiring import plan
from sculptor.lang import compile_source

SOURCE = """board b {{ port = "/dev/null" }}
ir_proximity ir {{ pin = "A0" }}
sma_wire w {{ pin = "pca:0"  max_on_time = 2 s  cooldown = {cooldown} }}
sma_controller c {{ drives = w }}
node n : half_fin {{ output = c  inputs = [ir] }}
"""


def test_a_cooldown_the_board_cannot_be_configured_with_is_an_error_at_validate():
    # `cooldown` has no upper bound: 5,000,000 s validates clean, then `sculptor run` dies in
    # struct.pack (CONFIGURE's min_cool_ms is a u32 of milliseconds) with a traceback, not a
    # diagnostic, while the simulator runs the 5e9 ms (and, for 1e13 s, overflows int64 in
    # limiter.py's episode x min_cool_ms and lets the wire back on after a short rest).
    result = compile_source(SOURCE.format(cooldown="5000000 s"), "t.sculpt")
    if any(d.is_error for d in result.diagnostics):
        return  # refused at validate: fine
    wiring = plan(board_layouts(result.graph)["b"])
    p.encode(wiring.configure, 0, 1)  # struct.error: 'I' format requires 0 <= number <= 4294967295


def test_following_e313s_hint_for_the_cooldown_clears_e313():
    # The hint "Make cooldown at least X s" prints the exact need with :g (6 significant digits,
    # rounded either way) while the check compares whole milliseconds: for sma_max_on = 121 ms,
    # sma_cooldown = 10 s and a 100 ms wire the need is 8264.46 ms, the hint says 8.26446 s, that
    # is 8264 ms, and E313 fires again with the same hint.
    source = """board b {{ port = "/dev/null"  sma_max_on = 121 ms  sma_cooldown = 10 s }}
ir_proximity ir {{ pin = "A0" }}
sma_wire w {{ pin = "pca:0"  max_on_time = 100 ms  cooldown = {cooldown} }}
sma_controller c {{ drives = w }}
node n : half_fin {{ output = c  inputs = [ir] }}
"""
    first = [d for d in compile_source(source.format(cooldown="1 s"), "t.sculpt").diagnostics if d.code == "E313"]
    assert first, "the 1 s cool-down is looser than the board's ceiling"
    hint = first[0].hint.split("at least ", 1)[1].split(" s", 1)[0]
    again = compile_source(source.format(cooldown=f"{hint} s"), "t.sculpt").diagnostics
    assert not [d for d in again if d.code == "E313"], (hint, [d.message for d in again])
