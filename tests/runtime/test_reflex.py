"""The hybrid engine: a reflex answers within one I/O cycle, CBLA learns from what it did (docs/cbla.md "Reflex")."""

from __future__ import annotations

import numpy as np
import pytest

from sculptor.analysis.behaviour import latency
from sculptor.backends.sim import Scenario, SimBackend
from sculptor.backends.sim.scenario import PlacedObject
from sculptor.record import Recorder, SessionInfo
from sculptor.record.reader import LogReader
from sculptor.runtime import ListSink, Runtime, VirtualClock, simulate

from .graphs import small_graph
from .loopback import Loopback

LIGHT, LED = "c1.l0.light", "c1.l0.led"
SEEN = 2.3  # an object comes before the Light's IR between the node's ticks (1 s period)


def _run(engine: str, until: float) -> tuple[Runtime, ListSink]:
    sink = ListSink()
    rt = Runtime(small_graph(fins=0), Loopback([("c1.l0.ir", SEEN, 60.0)]), seed=3, sink=sink, engine=engine)
    rt.run(until, VirtualClock())
    return rt, sink


def test_the_reflex_sets_the_output_in_the_cycle_that_first_reads_the_trigger():
    rt, sink = _run("hybrid", 2.6)
    first_read = np.ceil(SEEN / rt.io_period) * rt.io_period  # the first exchange that reads the object
    rows = [r for r in sink.records if r.node == LIGHT and r.engine == "reflex"]
    assert rows and rows[0].time == pytest.approx(first_read) and rows[0].output == 1.0
    assert rows[0].time - SEEN < rt.io_period  # within one I/O cycle of the trigger
    assert rt.io.targets[rt.plan.levels.index(LED)] == 1.0
    # the exchange after that cycle carries the LED moving up toward 1
    sent = [(t, out[LED]) for _, t, out in rt.backend.exchanges]
    k = next(i for i, (t, _) in enumerate(sent) if t == pytest.approx(first_read))
    assert sent[k + 1][1] > sent[k][1]


def test_without_the_reflex_cbla_answers_only_at_its_next_tick():
    rt, sink = _run("cbla", 2.9)
    assert not [r for r in sink.records if r.engine == "reflex"]
    assert [r.time for r in sink.records if r.node == LIGHT][-1] == 2.0


def _last_exemplar_action(rt: Runtime) -> float:
    engine = rt.by_name[LIGHT].cbla
    regions = engine.regions()
    newest = max(regions, key=lambda r: len(r.sm))  # one region this early: the exemplars of every tick
    return float(newest.sm[-1, -1])


def test_reflex_ticks_are_exemplars_with_the_mean_output_of_their_period():
    rt, sink = _run("hybrid", 3.01)
    ticks = {r.time: r for r in sink.records if r.node == LIGHT and r.time in (2.0, 3.0)}
    chosen = ticks[2.0].output  # CBLA's action of tick 2.0, until the reflex took over
    cycles = np.arange(2.0 + rt.io_period, 3.0 + 1e-9, rt.io_period)
    before = int(np.sum(cycles <= np.ceil(SEEN / rt.io_period) * rt.io_period + 1e-9))
    expected = (before * chosen + (len(cycles) - before) * 1.0) / len(cycles)
    assert _last_exemplar_action(rt) == pytest.approx(expected, abs=1e-12)
    assert ticks[3.0].engine == "reflex" and ticks[3.0].error is not None  # learnt, and the reflex kept the LED


def test_without_the_reflex_the_exemplar_is_the_learners_own_action():
    rt, sink = _run("cbla", 3.01)
    chosen = [r for r in sink.records if r.node == LIGHT and r.time == 2.0][0].output
    assert _last_exemplar_action(rt) == pytest.approx(chosen, abs=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_hybrid_answers_a_seeded_scenario_no_later_than_the_rules_plus_one_cycle(tmp_path, seed):
    """Threshold: median and worst latency of the hybrid <= the prescribed engine's + one I/O cycle."""
    g = small_graph(fins=1)
    scenario = Scenario(objects=(PlacedObject("c1.l0.ir", 5.3, 9.0, distance=0.15),
                                 PlacedObject("c1.f0.ir_f", 12.7, 30.0, distance=0.15),
                                 PlacedObject("c1.l0.ir", 21.45, 25.0, distance=0.15)))
    found = {}
    for engine in ("prescribed", "hybrid"):
        path = tmp_path / f"{engine}.sqlite"
        simulate(g, SimBackend(scenario), scenario, duration=40.0, seed=seed, engine=engine,
                 sink=Recorder.create(path, SessionInfo(graph=g, backend="sim", seed=seed)))
        with LogReader(path) as log:
            found[engine] = latency(log, log.session().id, 0.0, 40.0)
    cycle = Runtime(g, SimBackend()).io_period
    hybrid, rules = found["hybrid"], found["prescribed"]
    assert hybrid.entries == rules.entries == 3 and hybrid.answered == 3
    assert hybrid.median <= rules.median + cycle
    assert max(hybrid.latencies) <= max(rules.latencies) + cycle
    assert max(hybrid.latencies) < cycle  # each answer decided in the cycle that read the object


def test_a_hybrid_run_resumes_from_its_learners(tmp_path):
    """The CBLA engines of a hybrid run continue from their snapshots, and the reflex still answers."""
    from sculptor.cbla import CBLAEngine

    g = small_graph(fins=0)
    saved = {}
    simulate(g, Loopback([("c1.l0.ir", 2.3, 4.0)]), duration=6.0, seed=1, engine="hybrid",
             snapshot=lambda t, states: saved.update((node, (meta, arrays)) for node, meta, arrays in states))
    learners = {n: CBLAEngine.from_state(*state) for n, state in saved.items()}
    ticks_before = learners[LIGHT].tick_
    sink = ListSink()
    rt = Runtime(g, Loopback([("c1.l0.ir", 8.3, 9.0)]), seed=1, sink=sink, engine="hybrid", learners=learners)
    rt.run(10.0, VirtualClock())
    assert rt.by_name[LIGHT].cbla is learners[LIGHT] and learners[LIGHT].tick_ > ticks_before
    assert [r.time for r in sink.records if r.engine == "reflex"][0] == pytest.approx(np.ceil(8.3 / rt.io_period) * rt.io_period)


FIN, WIRE = "c1.f0.half_fin", "c1.f0.sma"


def _wire_changes(gap: float | None) -> list[float]:
    """Times the Half-Fin's wire target changed (by CBLA or the reflex), its node ticking every 0.5 s and
    its IR flapping across the threshold every 0.1 s for 6 s (``gap`` None: the wire's own min_period)."""
    flapping = [("c1.f0.ir_f", t, t + 0.1) for t in np.arange(1.0, 7.0, 0.2)]
    sink = ListSink()
    rt = Runtime(small_graph(lights=0, fins=1, fin_period=0.5), Loopback(flapping), seed=3, sink=sink,
                 engine="hybrid")
    if gap is not None:
        rt.by_name[FIN].reflex_gap = gap
    rt.run(8.0, VirtualClock())
    rows = [(r.time, r.output) for r in sink.records if r.node == FIN]
    return [t for (t, out), (_, before) in zip(rows[1:], rows) if out != before]


def test_the_reflex_changes_an_sma_wire_at_most_once_per_its_min_period():
    # the test graph's wire has min_period 0.5 s (tests/runtime/graphs.py SMA), the node's period too
    paced = _wire_changes(None)
    assert len(paced) >= 5 and min(np.diff(paced)) >= 0.5 - 1e-9
    unpaced = _wire_changes(0.0)  # control: without the gap the reflex answers right after CBLA's ticks
    assert min(np.diff(unpaced)) < 0.5
