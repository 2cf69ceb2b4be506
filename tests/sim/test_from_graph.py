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
