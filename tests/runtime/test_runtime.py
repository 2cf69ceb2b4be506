"""The runtime on small hand-built graphs: rates, I/O batching, averaging, switching, safety."""

from __future__ import annotations

import numpy as np
import pytest

from .graphs import small_graph
from .loopback import Loopback
from sculptor.runtime.clock import VirtualClock
from sculptor.runtime.records import ListSink
from sculptor.runtime.runtime import Runtime
from sculptor.contracts.switching import Switch, SwitchError


def _runtime(graph, backend=None, **kw):
    return Runtime(graph, backend or Loopback(), **kw)


def test_nodes_tick_at_their_own_periods_and_boards_exchange_once_per_cycle():
    g = small_graph(clusters=2)
    backend, sink = Loopback(), ListSink()
    rt = _runtime(g, backend, sink=sink, io_period=0.1)
    rt.run(60.0, VirtualClock())
    per_node = {r.name: r.ticks for r in rt.runners}
    assert per_node == {"c1.l0.light": 60, "c1.f0.half_fin": 12, "c2.l0.light": 60, "c2.f0.half_fin": 12}
    # one exchange per board per 0.1 s cycle, carrying all of the board's outputs
    assert len(backend.exchanges) == 2 * 600
    assert all(set(o) == {f"{b[:2]}.l0.led", f"{b[:2]}.f0.sma"} for b, _, o in backend.exchanges)
    times = [r.time for r in sink.records]
    assert times == sorted(times)


def test_sensors_are_averaged_over_the_period_and_normalised():
    g = small_graph(clusters=1, light_period=1.0)
    backend = Loopback(objects=[("c1.l0.ir", 2.05, 2.55)])  # samples 2.1 .. 2.5 s
    sink = ListSink()
    rt = _runtime(g, backend, sink=sink, io_period=0.1)
    rt.run(4.0, VirtualClock())
    seen = [r.sensors for r in sink.records if r.node == "c1.l0.light"]
    ir = [s[1] for s in seen]  # tick k sees the samples of (k-1 + 0.1, k]
    # the tick at 3 s averages the 9 samples after the one (2.1 s) read before its action applied:
    # 4 at 2500 counts (2.2 .. 2.5 s), 5 at 100
    assert ir[3] == pytest.approx((4 * 2500 + 5 * 100) / 9 / 4095)
    assert ir[2] == pytest.approx(100 / 4095)
    assert all(0.0 <= x <= 1.0 for s in seen for x in s)


def test_virtual_inputs_carry_the_source_nodes_output():
    g = small_graph(clusters=1, link_lights=True)
    sink = ListSink()
    rt = _runtime(g, sink=sink, io_period=0.1)
    rt.run(11.0, VirtualClock())
    light = {r.time: r.output for r in sink.records if r.node == "c1.l0.light"}
    fin = [r.sensors for r in sink.records if r.node == "c1.f0.half_fin"]
    # the fin's tick at 10 s averages samples 5.2 .. 10.0 s of node:c1.l0.light (5.1 s was read
    # before the fin's action applied); the sample at 6.0 s is taken before the light's tick at
    # 6.0 s, so it still holds tick 5's output: 9 samples of tick 5, then 10 of each later tick
    expected = (9 * light[5.0] + 10 * sum(light[k] for k in (6.0, 7.0, 8.0, 9.0))) / 49
    assert fin[2][-1] == pytest.approx(expected)
    assert len(set(light.values())) > 5  # the light really varied


def test_switching_pauses_learning_and_resumes_where_it_was():
    g = small_graph(clusters=2)
    sink = ListSink()
    rt = _runtime(g, sink=sink, io_period=0.1, switches=[Switch(10.0, "prescribed", "c1"), Switch(20.0, "cbla", None)])
    rt.run(30.0, VirtualClock())
    engines = {(r.node, r.time): r.engine for r in sink.records}
    errors = {(r.node, r.time): r.error for r in sink.records}
    # c1 ran prescribed from 10 s to 20 s; back on CBLA it resumes without scoring the stale prediction
    assert [t for (n, t), e in engines.items() if n == "c1.l0.light" and e == "prescribed"] == [float(t) for t in range(10, 20)]
    assert errors[("c1.l0.light", 20.0)] is None and errors[("c1.l0.light", 21.0)] is not None
    assert all(e == "cbla" for (n, t), e in engines.items() if n == "c2.l0.light")
    assert engines[("c1.l0.light", 15.0)] == "prescribed" and engines[("c2.l0.light", 15.0)] == "cbla"
    assert engines[("c1.l0.light", 20.0)] == "cbla"
    switches = [e for e in sink.events if e.kind == "switch"]
    assert [(e.time, e.source, e.detail["engine"]) for e in switches] == [
        (10.0, "c1.l0.light", "prescribed"), (10.0, "c1.f0.half_fin", "prescribed"),
        (20.0, "c1.l0.light", "cbla"), (20.0, "c1.f0.half_fin", "cbla"),
    ]
    assert rt.switch("prescribed", "c2.f0.half_fin") == ["c2.f0.half_fin"]
    with pytest.raises(SwitchError, match="neither a cluster"):
        rt.switch("cbla", "c9")
    with pytest.raises(SwitchError, match="unknown engine"):
        rt.switch("random")


def test_cbla_state_is_untouched_while_prescribed_runs():
    rt = _runtime(small_graph(), io_period=0.1)
    clock = VirtualClock()
    rt.run(30.0, clock)
    engine = rt.by_name["c1.l0.light"].cbla
    before = engine.get_state()
    assert rt.switch("prescribed") == ["c1.l0.light", "c1.f0.half_fin"]
    rt.run(60.0, clock)
    after = engine.get_state()
    assert before[0] == after[0]
    assert before[1].keys() == after[1].keys()
    assert all(np.array_equal(before[1][k], after[1][k]) for k in before[1])
    rt.switch("cbla")
    rt.run(70.0, clock)
    assert engine.get_state()[0] != before[0]  # learning continued


def test_close_sets_safe_state_and_closes_everything_once():
    backend, sink = Loopback(), ListSink()
    rt = _runtime(small_graph(), backend, sink=sink)
    rt.run(2.0, VirtualClock())
    rt.close()
    rt.close()
    assert backend.safe and backend.closed and sink.closed
    assert not rt.io.levels.any()


def test_sma_levels_never_exceed_the_wire_limit_under_full_demand():
    g = small_graph(start_engine="prescribed")
    backend = Loopback(objects=[("c1.f0.ir_f", 0.0, 100.0)])  # the fin rule asks for full power all along
    rt = _runtime(g, backend, io_period=0.1)
    rt.run(100.0, VirtualClock())
    sma = [o["c1.f0.sma"] for b, t, o in backend.exchanges]
    assert max(sma) <= 0.4 + 1e-12 and max(sma) > 0.2


def test_graphs_the_runtime_cannot_run_safely_are_refused_with_the_fix():
    import dataclasses

    from sculptor.runtime.plan import PlanError

    g = small_graph(clusters=1)
    fast = dataclasses.replace(g, nodes=tuple(
        dataclasses.replace(n, period=0.25) if n.kind == "half_fin" else n for n in g.nodes))
    with pytest.raises(PlanError, match="shortest safe period is 0.5 s; give the node a longer period"):
        _runtime(fast)
    light, fin = g.nodes
    twice = dataclasses.replace(g, nodes=(light, dataclasses.replace(fin, output=light.output)))
    with pytest.raises(PlanError, match="both write 'c1.l0.led'; a channel has one writer"):
        _runtime(twice)
    missing = dataclasses.replace(g, nodes=(dataclasses.replace(light, inputs=("c1.l0.nothing",)), fin))
    with pytest.raises(PlanError, match="reads 'c1.l0.nothing', which no device or node provides"):
        _runtime(missing)
    rule = light.prescribed.rules[0]
    stray = dataclasses.replace(rule, trigger=dataclasses.replace(rule.trigger, on=(
        dataclasses.replace(rule.trigger.on[0], input="c1.l0.gone"),)))
    bad_rules = dataclasses.replace(light, prescribed=dataclasses.replace(light.prescribed, rules=(stray,)))
    with pytest.raises(PlanError, match="prescribed rules of node 'c1.l0.light' read 'c1.l0.gone'"):
        _runtime(dataclasses.replace(g, nodes=(bad_rules, fin)))
    bad_cbla = dataclasses.replace(g, nodes=(dataclasses.replace(light, cbla={**light.cbla, "split_threshold": 0}), fin))
    with pytest.raises(PlanError, match="node 'c1.l0.light': CBLA parameter 'split_threshold'"):
        _runtime(bad_cbla)


def test_an_average_driver_smooths_its_channel_over_its_window():
    import dataclasses

    from sculptor.graph import Driver

    g = small_graph()
    g = dataclasses.replace(g, drivers=g.drivers + (Driver("c1.l0.ir.avg", "average", "c1.l0.ir", {"window": 4}),))
    backend = Loopback(objects=[("c1.l0.ir", 1.0, 100.0)])  # the IR jumps from 100 to 2500 counts at 1 s
    rt = _runtime(g, backend, io_period=0.1)
    clock, slot = VirtualClock(), rt.plan.value_slot("c1.l0.ir")
    seen = []
    for k in range(8, 16):  # cycles at 0.8 .. 1.5 s
        rt.run(k / 10 + 0.05, clock)
        seen.append(rt.values[slot])
    # the mean of the last 4 samples: steps of 600 counts over 4 cycles from 1.0 s on
    assert seen == pytest.approx([100, 100, 700, 1300, 1900, 2500, 2500, 2500])
