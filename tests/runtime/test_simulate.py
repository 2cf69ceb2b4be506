"""simulate() on the real simulated sculpture: determinism, prescribed response, scenario switches, Ctrl-C."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from .graphs import small_graph
from sculptor.backends.sim import Scenario, SimBackend
from sculptor.backends.sim.scenario import EngineSwitch, PlacedObject
from sculptor.lang import compile_source
from sculptor.runtime import ListSink, TraceHash, simulate
from sculptor.runtime.clock import NS
from sculptor.runtime.simulate import SpeedError, parse_speed, run_length


def _trace(graph, scenario, seed, duration=60.0):
    h = TraceHash()
    simulate(graph, SimBackend(scenario), scenario, duration=duration, seed=seed, sink=h)
    return h.hexdigest(), h.node_ticks


def test_same_file_scenario_and_seed_give_an_identical_trace():
    g = small_graph(clusters=2, lights=2, fins=2)
    sc = Scenario(objects=(PlacedObject("c1.f0.ir_f", 20.0, 30.0),))
    a, b, c = _trace(g, sc, 5), _trace(g, sc, 5), _trace(g, sc, 6)
    assert a == b
    assert a[1] == 2 * (2 * 60 + 2 * 12)
    assert c[0] != a[0]  # the seed matters


class PerBoard(SimBackend):
    """The simulated sculpture without its optional batched exchange: the runtime's per-board path."""

    batch_exchange = None


def test_the_batched_exchange_gives_the_trace_of_one_exchange_per_board():
    g = small_graph(clusters=2, lights=2, fins=2)
    sc = Scenario(objects=(PlacedObject("c1.f0.ir_f", 20.0, 30.0),))
    each, batched = TraceHash(), TraceHash()
    simulate(g, PerBoard(sc), sc, duration=60.0, seed=5, sink=each)
    simulate(g, SimBackend(sc), sc, duration=60.0, seed=5, sink=batched)
    assert each.hexdigest() == batched.hexdigest() and each.node_ticks == batched.node_ticks > 0


def test_the_test_bed_file_with_a_scenario_and_seed_replays_bit_for_bit():
    from pathlib import Path

    from sculptor.backends.sim import load_scenario
    from sculptor.lang import compile_file

    examples = Path(__file__).resolve().parents[2] / "examples"
    graph = compile_file(str(examples / "testbed.sculpt")).graph
    sc = load_scenario(examples / "scenarios" / "single_trigger.toml")
    runs = []
    for seed in (11, 11, 12):
        h = TraceHash()
        simulate(graph, SimBackend(sc), sc, duration=20.0, seed=seed, sink=h)
        runs.append((h.hexdigest(), h.node_ticks))
    assert runs[0] == runs[1] and runs[0][1] == 24 * 40 + 12 * 20 + 24 * 4  # Reflex 0.5 s, Light 1 s, Half-Fin 5 s
    assert runs[2][0] != runs[0][0]


def test_a_prescribed_trigger_is_answered_within_one_node_period():
    """An object appears in front of the Light's IR at 10.3 s; the Light (period 1 s)
    must command full output at its first tick after that, i.e. by 11.3 s."""
    g = small_graph(start_engine="prescribed")
    sink, sc = ListSink(), Scenario(objects=(PlacedObject("c1.l0.ir", 10.3, 20.0, distance=0.15),))
    simulate(g, SimBackend(sc), sc, duration=25.0, seed=1, sink=sink)
    light = [(r.time, r.output) for r in sink.records if r.node == "c1.l0.light"]
    assert all(level == 0.0 for t, level in light if t < 10.3)
    first_on = min(t for t, level in light if level == 1.0)
    assert 10.3 < first_on <= 10.3 + 1.0
    # and it lets go after the object left (set 1.0 hold 3 s, then off)
    assert all(level == 0.0 for t, level in light if t >= 24.0)
    # the scenario's object is recorded as a trigger at its time (plots mark it)
    assert [(e.time, e.kind, e.source) for e in sink.events if e.kind != "cone"] == [(10.3, "trigger", "c1.l0.ir")]
    # and the sensor's cone reports it coming and going, at the first readings that see it and that do not
    cones = [(e.source, e.detail["entered"]) for e in sink.events if e.kind == "cone"]
    assert cones == [("c1.l0.ir", True), ("c1.l0.ir", False)]


def test_scenario_switches_are_applied_at_their_time():
    g = small_graph(clusters=2)
    sc = Scenario(switches=(EngineSwitch(10.0, "c2", "prescribed"), EngineSwitch(20.0, "all", "cbla")))
    sink = ListSink()
    simulate(g, SimBackend(sc), sc, duration=30.0, seed=2, sink=sink)
    eng = {(r.node, r.time): r.engine for r in sink.records}
    assert eng[("c2.l0.light", 9.0)] == "cbla" and eng[("c2.l0.light", 10.0)] == "prescribed"
    assert eng[("c2.l0.light", 19.0)] == "prescribed" and eng[("c2.l0.light", 20.0)] == "cbla"
    assert all(e == "cbla" for (n, t), e in eng.items() if n.startswith("c1."))
    assert [e.source for e in sink.events if e.kind == "switch"][:2] == ["c2.l0.light", "c2.f0.half_fin"]


def test_ctrl_c_ends_cleanly_with_safe_outputs_and_a_closed_sink():
    class Safe(SimBackend):
        def safe_state(self):
            super().safe_state()
            self.was_made_safe = True

    def interrupt(p):
        if p.time >= 20.0:
            raise KeyboardInterrupt

    sink, backend = ListSink(), Safe()
    summary = simulate(small_graph(), backend, duration=100.0, seed=1, sink=sink, progress=interrupt, chunk=5.0)
    assert summary.interrupted and 20.0 <= summary.duration < 100.0
    assert backend.was_made_safe and sink.closed


def test_speed_and_length_options():
    assert parse_speed("max") is None and parse_speed("realtime") == 1.0 and parse_speed("x10") == 10.0
    for bad in ("fast", "x0", "-2"):
        with pytest.raises(SpeedError, match="max, realtime or xN"):
            parse_speed(bad)
    g = small_graph()
    assert run_length(g, None, None, 10) == 50.0  # ten ticks of the 5 s Half-Fin
    assert run_length(g, Scenario(duration=42.0), None, None) == 42.0
    assert run_length(g, None, None, None) == 900.0
    with pytest.raises(ValueError, match="positive"):
        run_length(g, None, -1.0, None)


def test_realtime_speed_waits_for_every_deadline_measured_from_the_start():
    """Machine-independent: at x4 no tick runs before its deadline, so the run takes at
    least its last deadline / 4 of wall time (a virtual clock would not wait); every
    tick runs at a deadline on its task's grid from the start (lateness never shifts
    the schedule) and at most once (no catch-up burst), however late the machine ran."""
    import time

    g = small_graph()
    sink = ListSink()
    t0 = time.perf_counter()
    s = simulate(g, SimBackend(), duration=1.0, seed=1, speed="x4", sink=sink)
    elapsed = time.perf_counter() - t0
    last_io = (math.ceil(1.0 / s.io_period) - 1) * s.io_period  # the last I/O deadline before 1 s always runs
    assert s.duration == 1.0 and s.max_lateness >= 0.0
    assert elapsed >= s.wall_time >= last_io / 4
    period = {n.name: round(n.period * NS) for n in g.nodes}
    for node, ns in period.items():
        times = [round(r.time * NS) for r in sink.records if r.node == node]
        assert times[0] == 0 and all(t % ns == 0 for t in times), node
        assert times == sorted(set(times)), node


def test_the_trace_does_not_depend_on_the_process(tmp_path):
    """Two fresh interpreters with different hash seeds give the same trace digest."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    examples = Path(__file__).resolve().parents[2] / "examples"
    script = (
        "from sculptor.lang import compile_file\n"
        "from sculptor.backends.sim import SimBackend, load_scenario\n"
        "from sculptor.runtime import TraceHash, simulate\n"
        f"g = compile_file({str(examples / 'testbed.sculpt')!r}).graph\n"
        f"sc = load_scenario({str(examples / 'scenarios' / 'single_trigger.toml')!r})\n"
        "h = TraceHash()\n"
        "simulate(g, SimBackend(sc), sc, duration=10.0, seed=4, sink=h)\n"
        "print(h.hexdigest())\n"
    )
    digests = set()
    for hash_seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        digests.add(subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                                   check=True, timeout=120).stdout.strip())
    assert len(digests) == 1 and len(next(iter(digests))) == 64


def test_best_action_is_recorded_as_an_output_level_like_output():
    """With actions = range(0.2, 0.6), an unexplored tick's best action is the output level it set."""
    src = (Path(__file__).resolve().parents[2] / "examples" / "single_light.sculpt").read_text()
    src = src.replace("actions = range(0, 1, count = 100)", "actions = range(0.2, 0.6, count = 100)")
    result = compile_source(src, "single_light.sculpt")
    assert result.ok
    sink = ListSink()
    simulate(result.graph, SimBackend(), duration=20.0, seed=0, sink=sink)
    ticks = [r for r in sink.records if r.engine == "cbla"]
    assert len(ticks) > 300
    assert all(0.0 <= r.best_action <= 1.0 for r in ticks)
    greedy = [r for r in ticks if not r.explored]
    assert max(abs(r.best_action - r.output) for r in greedy) < 1e-12
    assert max(r.output for r in ticks) > 0.7  # the levels span the range, not the raw 0.2..0.6
