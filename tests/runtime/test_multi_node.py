"""Thesis 5.2 on examples/multi_node.sculpt with the shipped visitor scenario (seeded, ~5 s a seed).

The visitor enters the room at 370 s, reaches the shared IR sensor at 390 s
and has left by 510 s. Stated thresholds, for seeds 0, 1 and 2:

- after initial learning every node is idle: at least 95 % of its ticks
  from 300 s until the visitor enters;
- ALL FOUR nodes (the Light too) leave idle after the visitor enters and
  within one Fin period (12.5 s) of their reaching the sensor, and the Fin
  nodes all at the same tick (they share the sensor and the period);
- they explore (at least two active ticks each), then return to idle: at
  least 99 % of their ticks from 600 s on (the Light's idle exploration
  may wake it for a second now and then, as before the visitor), and every
  node is idle at its last tick.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sculptor.backends.sim import SimBackend, load_scenario
from sculptor.lang import compile_file
from sculptor.runtime import ListSink, simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ENTERS, ARRIVAL, FIN_PERIOD, GONE = 370.0, 390.0, 12.5, 600.0
NODES = {"light", "fin0.node", "fin1.node", "fin2.node"}


@pytest.fixture(scope="module", params=[0, 1, 2])
def ticks(request):
    graph = compile_file(str(EXAMPLES / "multi_node.sculpt")).graph
    scenario = load_scenario(EXAMPLES / "scenarios" / "multi_node_visitor.toml")
    sink = ListSink()
    simulate(graph, SimBackend(scenario), scenario, seed=request.param, sink=sink)
    by_node: dict[str, list] = {}
    for r in sink.records:
        by_node.setdefault(r.node, []).append(r)
    return by_node


def _idle_share(records, lo, hi):
    window = [r.idle for r in records if lo <= r.time < hi]
    return sum(window) / len(window)


def test_every_node_is_idle_after_initial_learning_and_again_after_the_visitor_left(ticks):
    assert set(ticks) == NODES
    for name, records in ticks.items():
        assert _idle_share(records, 300.0, ENTERS) >= 0.95, name
        assert _idle_share(records, GONE, 900.0) >= 0.99, name
        assert records[-1].idle, name


def test_all_four_nodes_leave_idle_when_the_visitor_walks_in_front_of_the_shared_sensor(ticks):
    woke = {name: min(r.time for r in records if r.time >= ENTERS and not r.idle) for name, records in ticks.items()}
    for name, t in woke.items():
        assert ENTERS < t <= ARRIVAL + FIN_PERIOD, (name, t)
    assert len({woke[name] for name in NODES - {"light"}}) == 1
    for name, records in ticks.items():
        active = [r for r in records if ENTERS <= r.time < GONE and not r.idle]
        assert len(active) >= 2, name
