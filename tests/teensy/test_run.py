"""A compiled .sculpt file running in real time on host-built boards over ptys.

Inputs set on the simulated pins reach the nodes (the rule fires), outputs
reach the pins, an unplugged board goes stale while the other keeps being
driven, and the end of the run leaves every output safe.
"""

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sculptor.backends.teensy.backend import TeensyBackend
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.live import run_on_boards
from sculptor.backends.teensy.session import LinkOptions
from sculptor.lang import compile_source
from sculptor.runtime.records import ListSink
from tests.interrupt import default_sigint

from .faultproxy import FaultProxy

CLUSTER = """
cluster {name} {{
    board teensy {{ port = "{port}"  protocol = 2 }}
    ambient_light als {{ pin = "A0"  range = 0..4095 }}
    high_power_led led {{ pin = "pwm0" }}
    node light : light {{
        output = led
        inputs = [als]
        period = 50 ms
        samples = 1
        start = prescribed
        prescribed {{
            when als > 1000 until als < 800 {{ set 100 % }}
            otherwise {{ off }}
        }}
    }}
}}
"""
ALS, LED = 24, 0


def sculpture(ports):
    text = 'sculpture "lights on ptys"\n' + "".join(CLUSTER.format(name=f"c{i}", port=p) for i, p in enumerate(ports))
    result = compile_source(text, "lights.sculpt")
    assert result.graph is not None, result.diagnostics
    return result.graph


def test_inputs_reach_the_rules_and_outputs_reach_the_pins(board):
    board.set_input(ALS, 2000)
    sink, states = ListSink(), []

    def update(state):
        states.append(state)
        if state.time >= 0.6:
            board.set_input(ALS, 100)  # the room goes dark: the rule must let go

    summary = run_on_boards(sculpture([board.pty]), TeensyBackend(), duration=1.5, sink=sink, update=update)
    assert board.wait_for(lambda: board.output(LED) == 0)  # the firmware's report of the last change may lag
    history = [v for _, v in board.outputs(LED)]
    assert 4095 in history and history[-1] == 0
    assert history.index(4095) < len(history) - 1  # on first, then off
    ticks = [r for r in sink.records if r.node == "c0.light"]
    assert max(r.sensors[0] for r in ticks) > 0.45 and min(r.sensors[0] for r in ticks) < 0.05  # 2000 and 100 of 4095
    # 1.5 s of a 50 ms node: each deadline ticked, or was skipped and reported (a loaded machine skips some)
    skipped = sum(e.detail["missed"] for e in sink.events if e.kind == "overrun" and e.source.startswith("nodes@"))
    assert summary.node_ticks >= 5 and summary.node_ticks + skipped >= 29 and not summary.interrupted
    assert states[-1].boards[0].connected and states[-1].boards[0].exchanges >= 5


def test_an_unplugged_board_goes_stale_and_the_other_runs_on(boards, tmp_path):
    a, b = boards[0], boards[1]
    proxy = FaultProxy(a.pty, tmp_path / "a", seed=1)
    a.set_input(ALS, 2000)
    b.set_input(ALS, 2000)
    sink, seen = ListSink(), {}

    def update(state):
        t = state.time
        if 0.5 <= t < 0.55 and proxy.plugged:
            proxy.unplug()
        if t >= 1.2 and not proxy.plugged:
            proxy.replug()
            seen["replugged"] = time.monotonic()
        if "replugged" in seen and "back" not in seen and not state.boards[0].stale and state.boards[0].connected:
            seen["back"] = time.monotonic()
        if 0.8 <= t < 1.2:
            seen.setdefault("stale_a", state.boards[0].stale)
            seen.setdefault("b_exchanges_at_0.8", state.boards[1].exchanges)
        if t >= 1.15:
            seen.setdefault("b_exchanges_at_1.15", state.boards[1].exchanges)

    try:
        run_on_boards(sculpture([str(proxy.link), b.pty]), TeensyBackend(LinkOptions(reply_timeout=0.05)),
                      duration=2.5, sink=sink, update=update, chunk=0.05)
    finally:
        proxy.close()
    assert seen["stale_a"]
    assert seen["b_exchanges_at_1.15"] - seen["b_exchanges_at_0.8"] >= 4  # b kept being driven
    assert seen.get("back", float("inf")) - seen["replugged"] < 1.0, "a was not back within 1 s of the replug"
    kinds = [(e.kind, e.source) for e in sink.events]
    assert ("stale", "c0.teensy") in kinds and ("reconnect", "c0.teensy") in kinds
    assert all(hb.wait_for(lambda hb=hb: hb.output(LED) == 0) for hb in (a, b))  # the run ended safe


class FailingSink(ListSink):
    """A recorder that breaks half a second into the run (a full disk, say)."""

    def ticks(self, block):
        if block.time >= 0.5:
            raise RuntimeError("disk full")
        super().ticks(block)


def test_a_fatal_error_sets_every_output_safe_before_it_surfaces(board):
    board.set_input(ALS, 2000)
    with pytest.raises(RuntimeError, match="disk full"):
        run_on_boards(sculpture([board.pty]), TeensyBackend(), duration=5.0, sink=FailingSink())
    assert 4095 in board.values_seen(LED)
    assert board.wait_for(lambda: board.output(LED) == 0, timeout=1.0)
    assert board.switched_off_by_host(LED)  # at once, not by the board's own 200 ms host timeout


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)],
                         ids=["ctrl-c", "sigterm", "sighup"])
def test_ctrl_c_sigterm_or_sighup_sets_every_output_safe(board, tmp_path, signum, code):
    """SIGTERM (`systemctl stop`, `kill`) and SIGHUP (the terminal closed) stop a run as Ctrl-C does,
    exiting 128 + the signal's number."""
    board.set_input(ALS, 2000)
    sculpt = tmp_path / "light.sculpt"
    sculpt.write_text('sculpture "ctrl-c"\n' + CLUSTER.format(name="c0", port=board.pty))
    sculptor = Path(sys.executable).parent / "sculptor"  # the installed console script
    proc = subprocess.Popen([str(sculptor), "run", str(sculpt), "--no-live", "--no-log"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=default_sigint)
    try:
        assert board.wait_for(lambda: board.output(LED) == 4095, timeout=10.0)
        proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:  # a failed wait must not leave a run without end behind
            proc.kill()
            proc.wait()
    assert proc.returncode == code, stderr
    assert "interrupted: outputs set safe" in stdout and "Traceback" not in stderr
    assert board.wait_for(lambda: board.output(LED) == 0, timeout=1.0) and board.switched_off_by_host(LED)


def test_a_sculpture_without_boards_is_refused():
    result = compile_source('sculpture "nothing"\n', "empty.sculpt")
    with pytest.raises(HardwareError, match="declares no boards"):
        TeensyBackend().start(result.graph, seed=0)


def test_the_test_bed_runs_on_four_boards(firmware):
    import dataclasses

    from sculptor.lang import compile_file

    from .hostfw import REPO, start_board

    four = []
    try:
        graph = compile_file(str(REPO / "examples" / "testbed.sculpt")).graph
        for i, declared in enumerate(graph.boards):  # one by one, so the finally stops every board that started
            four.append(start_board(firmware, f"c{i + 1}", graph, declared.name))
        boards = tuple(dataclasses.replace(b, serial=None, port=hb.pty) for b, hb in zip(graph.boards, four))
        graph = dataclasses.replace(graph, boards=boards)
        for hb in four:
            for port in range(24, 33):  # IR and light sensors of the cluster
                hb.set_input(port, 600)
        sink, states = ListSink(), []
        summary = run_on_boards(graph, TeensyBackend(LinkOptions(reply_timeout=0.05)), duration=3.0, sink=sink,
                                update=states.append)
        ended_safe = [hb.wait_for(lambda hb=hb: all(hb.output(p) == 0 for p in range(24))) for hb in four]
    finally:
        for hb in four:
            hb.stop()
    assert summary.nodes == 60 and {r.node for r in sink.records} == {n.name for n in graph.nodes}
    # every board answered nearly every I/O cycle (a reply or two may miss on a loaded machine)
    assert all(b.connected and b.exchanges >= 0.8 * summary.io_cycles for b in states[-1].boards)
    for hb in four:
        driven = {p for p in range(24) if any(v for _, v in hb.outputs(p))}
        assert len(driven) >= 5, (hb.pty, driven)  # CBLA moved several of its 15 outputs
    assert all(ended_safe)  # and the run ended with all of them safe
    light = [r for r in sink.records if graph.node(r.node).kind == "light"]
    assert light and all(abs(r.sensors[0] - 600 / 4095) < 1e-9 for r in light)  # its light sensor, normalised
