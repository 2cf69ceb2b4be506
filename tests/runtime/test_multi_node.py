"""Thesis 5.2 on examples/multi_node.sculpt with the shipped visitor scenario (seeded, slow-ish: ~10 s).

Stated thresholds: before the visitor (300-390 s) every node is idle on at
least 95 % of its ticks; the visitor reaches the shared IR sensor at 390 s
and every Fin node leaves idle within one Fin period (12.5 s), all at the
same tick; after the visitor has gone (from 600 s) every node is idle on
every tick. The Light node of this example does not leave idle (see
docs/runtime.md, "Known deviations"), so it is held to the idle-before and
idle-after thresholds only.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sculptor.backends.sim import load_scenario
from sculptor.lang import compile_file
from sculptor.runtime import ListSink, simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ARRIVAL, FIN_PERIOD = 390.0, 12.5


@pytest.fixture(scope="module")
def ticks():
    graph = compile_file(str(EXAMPLES / "multi_node.sculpt")).graph
    scenario = load_scenario(EXAMPLES / "scenarios" / "multi_node_visitor.toml")
    sink = ListSink()
    simulate(graph, scenario, seed=0, sink=sink)
    by_node: dict[str, list] = {}
    for r in sink.records:
        by_node.setdefault(r.node, []).append(r)
    return by_node


def _idle_share(records, lo, hi):
    window = [r.idle for r in records if lo <= r.time < hi]
    return sum(window) / len(window)


def test_every_node_is_idle_before_the_visitor_and_after_they_left(ticks):
    assert set(ticks) == {"light", "fin0.node", "fin1.node", "fin2.node"}
    for name, records in ticks.items():
        assert _idle_share(records, 300.0, ARRIVAL) >= 0.95, name
        assert _idle_share(records, 600.0, 900.0) == 1.0, name


def test_the_fin_nodes_leave_idle_together_when_the_visitor_arrives(ticks):
    woke = {}
    for name in ("fin0.node", "fin1.node", "fin2.node"):
        woke[name] = min(r.time for r in ticks[name] if r.time >= ARRIVAL and not r.idle)
    assert len(set(woke.values())) == 1
    assert ARRIVAL < next(iter(woke.values())) <= ARRIVAL + FIN_PERIOD
    # they explore for a while, then go idle again once the changed scene is learnt
    for name in woke:
        active = [r for r in ticks[name] if ARRIVAL <= r.time < 600.0 and not r.idle]
        assert len(active) >= 2, name
