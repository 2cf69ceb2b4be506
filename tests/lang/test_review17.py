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
