"""The sim built from compiled .sculpt examples, and the shipped scenarios checked against them."""

from __future__ import annotations

from pathlib import Path

import pytest

from sculptor.backends.sim import ScenarioError, SimBackend, load_scenario, parse_scenario
from sculptor.backends.sim.from_graph import sculpture_from_graph
from sculptor.lang import compile_file

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "examples" / "scenarios").glob("*.toml"))


def _graph(name: str):
    result = compile_file(str(ROOT / "examples" / name))
    assert result.graph is not None, result.diagnostics
    return result.graph


def test_every_shipped_scenario_loads():
    names = {p.stem for p in SCENARIOS}
    assert {"single_node", "multi_node_visitor", "single_trigger", "no_trigger"} <= names
    for path in SCENARIOS:
        scenario = load_scenario(path)
        assert scenario.description and (scenario.duration or scenario.steps)


def test_single_light_graph_led_lights_its_own_sensor():
    graph = _graph("single_light.sculpt")
    load_scenario(ROOT / "examples" / "scenarios" / "single_node.toml").validate_against(graph)
    backend = SimBackend()
    backend.start(graph, seed=2)
    board = graph.boards[0].name
    dark = backend.exchange(board, {"led": 1.0}, 0.05).values
    lit = backend.exchange(board, {}, 0.10).values
    assert set(dark) == {"als"}
    assert lit["als"] > dark["als"] + 2500


def test_prescribed_example_builds_and_reads_every_input():
    graph = _graph("prescribed.sculpt")
    sculpture = sculpture_from_graph(graph)
    inputs = {c.name for c in graph.channels if c.direction == "input"}
    outputs = {c.name for c in graph.channels if c.direction == "output"}
    assert {d.name for d in sculpture.devices} == {d.name for d in graph.devices}
    backend = SimBackend()
    backend.start(graph, seed=2)
    seen = set()
    for board in graph.boards:
        mine = {c for c in outputs if graph.device(c.split(".acc")[0]).board == board.name}
        seen |= set(backend.exchange(board.name, dict.fromkeys(mine, 0.5), 0.1).values)
    assert seen == inputs


def test_validation_names_unknown_sensors_clusters_and_nodes():
    graph = _graph("prescribed.sculpt")
    scenario = parse_scenario(
        '[[object]]\nin_front_of = "c1.ir_z"\nfrom = 1\nuntil = 2\n'
        '[[switch]]\nat = 5\ntarget = "c1.fim"\nengine = "cbla"\n'
        '[[visitor]]\npath = [{at = 0, near = "c9"}]\n',
        "bad.toml",
    )
    with pytest.raises(ScenarioError) as info:
        scenario.validate_against(graph)
    message = str(info.value)
    assert "bad.toml:2: object[1].in_front_of: no IR proximity sensor 'c1.ir_z'. did you mean 'c1.ir_" in message
    assert "bad.toml:7: switch[1].target: no cluster or node 'c1.fim'. did you mean 'c1.fin'?" in message
    assert "bad.toml:10: visitor[1].path[1].near: no device or unit 'c9'. known names include 'c1'" in message


def test_testbed_single_trigger_sim_from_the_compiled_graph():
    graph = _graph("testbed.sculpt")
    scenario = load_scenario(ROOT / "examples" / "scenarios" / "single_trigger.toml")
    backend = SimBackend(scenario)
    backend.start(graph, seed=5)
    inputs = {c.name for c in graph.channels if c.direction == "input"}
    board_of = {ch: d.board for d in graph.devices for ch in d.channels}
    outputs = {b.name: {c.name: 0.0 for c in graph.channels if c.direction == "output" and board_of[c.name] == b.name}
               for b in graph.boards}
    scout = []
    for k in range(880, 970):  # 440 s .. 485 s, every 0.5 s
        t = k * 0.5
        seen = {}
        for board in graph.boards:
            seen.update(backend.exchange(board.name, outputs[board.name], t).values)
        assert set(seen) == inputs
        scout.append((t, seen["c3.f2.ir_s"], max(v for ch, v in seen.items() if ch.endswith("ir_s") and ch != "c3.f2.ir_s")))
    during = [s for t, s, _ in scout if 450 <= t < 480]
    outside = [s for t, s, _ in scout if not 450 <= t < 480]
    assert min(during) > 1000 and max(outside) < 500  # the prescribed trigger threshold is 1000 counts
    assert max(o for _, _, o in scout) < 500  # no other scout IR sees the object


@pytest.mark.parametrize(("scenario", "sculpture"), [
    ("single_node", "single_light"), ("multi_node_visitor", "multi_node"),
    ("single_trigger", "testbed"), ("no_trigger", "testbed"), ("user_study", "testbed"),
])
def test_shipped_scenarios_fit_their_sculptures(scenario, sculpture):
    load_scenario(ROOT / "examples" / "scenarios" / f"{scenario}.toml").validate_against(_graph(f"{sculpture}.sculpt"))


def test_multi_node_visitor_walks_in_front_of_the_shared_sensor():
    graph = _graph("multi_node.sculpt")
    backend = SimBackend(load_scenario(ROOT / "examples" / "scenarios" / "multi_node_visitor.toml"))
    backend.start(graph, seed=1)
    board = graph.boards[0].name
    ir = {t: backend.exchange(board, {}, float(t)).values["ir"] for t in range(300, 600, 5)}
    assert max(v for t, v in ir.items() if t < 375 or t > 515) < 500
    assert min(v for t, v in ir.items() if 390 <= t <= 480) > 800
