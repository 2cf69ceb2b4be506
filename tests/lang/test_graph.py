"""The runtime graph's canonical JSON round-trips exactly, stores each CBLA
parameter set once, reads graphs of schema 1 (as old logs hold them) and
refuses other schema versions."""

import dataclasses
import json
from pathlib import Path

import pytest

from sculptor.lang import compile_file
from sculptor.record.graphinfo import node_clusters, node_positions

from sculptor.graph import (
    Action,
    Board,
    Channel,
    Cluster,
    ClusterActivity,
    Compare,
    Device,
    Driver,
    Graph,
    Link,
    Node,
    Prescribed,
    RandomActivation,
    Rule,
    SmaLimits,
    Span,
    Trigger,
)


ROOT = Path(__file__).resolve().parents[2]


def small_graph() -> Graph:
    span = Span("x.sculpt", 3, 5, 3, 20)
    pres = Prescribed(
        rules=(
            Rule(
                Trigger((Compare("c.ir", ">", 1000.0),), (Compare("c.ir", "<", 800.0),)),
                Action("set", 1.0, hold=3.0),
                (),
            ),
        ),
        otherwise=Action("set", 0.0),
        random=RandomActivation(1.0, None, Action("set", 1.0, hold=3.0), ("c.n2",), 0.05),
    )
    return Graph(
        sculpture="s",
        boards=(Board("c.b", "c", "teensy3.2", "123", None, 1, span),),
        devices=(
            Device("c.ir", "ir_proximity", "c.b", "14", None, (0.0, 4095.0), "counts", (0.0, 1.0, 2.0), None, ("c.ir",), span),
            Device("c.sma", "sma_wire", "c.b", "3", None, (0.0, 1.0), "level", None, SmaLimits(2.0, 10.0, 1.0, 2.0), ("c.sma",)),
        ),
        channels=(Channel("c.ir", "c.ir", "input", None, (0.0, 4095.0)), Channel("c.sma", "c.sma", "output", None, (0.0, 1.0))),
        drivers=(Driver("c.ctl", "sma_controller", "c.sma", {"k_heat": 1.0, "kp": 12.0}),),
        nodes=(
            Node("c.n", "c", "half_fin", 5.0, 20, "c.sma", "c.ctl", ("c.ir",), ("node:c.n2",),
                 {"model": "lasso", "action_range": (0.0, 1.0), "actions": None}, pres, "cbla", None, span),
        ),
        activities=(ClusterActivity("c.act", "c", ("c.sma",), 0.5, 0.5, 4.5, 0.9, (0.0, 0.5)),),
        links=(Link("c.n2", "c.n", "spatial"),),
        clusters=(Cluster("c", ("c.b",), ("c.n",), "c.act"),),
        link_set="spatial",
        link_sets=("spatial",),
        profile=None,
        profiles=(),
    )


def test_json_round_trip_is_exact():
    g = small_graph()
    text = g.to_json()
    back = Graph.from_json(text)
    assert back == g
    assert back.to_json() == text
    assert json.loads(text)["schema_version"] == 2


def _sorted_everywhere(value) -> bool:
    if isinstance(value, dict):
        return list(value) == sorted(value) and all(_sorted_everywhere(v) for v in value.values())
    if isinstance(value, list):
        return all(_sorted_everywhere(v) for v in value)
    return True


def test_json_is_sorted_and_one_element_per_line():
    graph = compile_file(str(ROOT / "examples" / "testbed.sculpt")).graph
    text = graph.to_json()
    data = json.loads(text)
    assert _sorted_everywhere(data) and text.endswith("}\n")
    lines = text.splitlines()
    for name in ("nodes", "devices", "channels", "drivers", "links", "boards", "clusters", "activities"):
        first = lines.index(f'  "{name}": [')
        assert lines[first + 1:first + 1 + len(data[name])] == [
            "    " + json.dumps(item, sort_keys=True) + ("," if i < len(data[name]) - 1 else "")
            for i, item in enumerate(data[name])], name


def test_each_cbla_parameter_set_is_stored_once():
    graph = compile_file(str(ROOT / "examples" / "testbed.sculpt")).graph
    data = json.loads(graph.to_json())
    assert sorted(data["cbla_sets"]) == ["half_fin", "light", "reflex"]
    assert {n["cbla"] for n in data["nodes"]} == {"half_fin", "light", "reflex"}
    for node in graph.nodes:
        assert data["cbla_sets"][node.kind] == json.loads(json.dumps(node.cbla))
    other = dataclasses.replace(graph.nodes[0], name="z.extra", cbla={**graph.nodes[0].cbla, "sensitivity": 0.5})
    wider = dataclasses.replace(graph, nodes=graph.nodes + (other,))
    data = json.loads(wider.to_json())
    assert data["nodes"][-1]["cbla"] == f"{other.kind}-2" and data["cbla_sets"][f"{other.kind}-2"]["sensitivity"] == 0.5
    assert Graph.from_json(wider.to_json()) == wider


def test_a_graph_of_schema_1_as_old_logs_hold_it_still_loads():
    text = (ROOT / "tests" / "fixtures" / "graph-schema1-single_light.json").read_text()
    old = json.loads(text)
    assert old["schema_version"] == 1 and isinstance(old["nodes"][0]["cbla"], dict)
    graph = Graph.from_json(text)
    assert graph.schema_version == 2 and graph.nodes[0].name == old["nodes"][0]["name"]
    assert json.loads(json.dumps(graph.nodes[0].cbla)) == old["nodes"][0]["cbla"]
    assert graph.nodes[0].span == Span(**old["nodes"][0]["span"])
    assert Graph.from_json(graph.to_json()) == graph
    assert node_clusters(text) == node_clusters(graph.to_json())
    assert node_positions(text) == node_positions(graph.to_json()) == {"light": (0.0, 0.1, 1.0)}


def test_a_span_is_one_readable_string():
    text = small_graph().to_json()
    assert '"span": "x.sculpt:3:5-3:20"' in text
    assert Span.parse("my-file:v2.sculpt:10:3-12:1") == Span("my-file:v2.sculpt", 10, 3, 12, 1)


def test_other_schema_version_refused():
    data = json.loads(small_graph().to_json())
    data["schema_version"] = 99
    with pytest.raises(ValueError, match="schema_version"):
        Graph.from_json(json.dumps(data))


def test_sensors_are_inputs_then_links():
    assert small_graph().node("c.n").sensors == ("c.ir", "node:c.n2")


@pytest.mark.parametrize("text", ["not json", "[]", '{"schema_version": 1}', '{"schema_version": 1, "boards": 3}',
                                  '{"schema_version": 2}', '{"schema_version": 2, "cbla_sets": {}, "nodes": [{"cbla": "x"}]}'])
def test_malformed_graph_json_is_a_value_error(text):
    with pytest.raises(ValueError):
        Graph.from_json(text)
