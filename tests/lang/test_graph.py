"""The runtime graph's canonical JSON round-trips exactly and refuses other schema versions."""

import json

import pytest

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
    assert json.loads(text)["schema_version"] == 1


def test_json_keys_sorted():
    text = small_graph().to_json()
    assert text == json.dumps(json.loads(text), sort_keys=True, indent=2) + "\n"


def test_other_schema_version_refused():
    data = json.loads(small_graph().to_json())
    data["schema_version"] = 99
    with pytest.raises(ValueError, match="schema_version"):
        Graph.from_json(json.dumps(data))


def test_sensors_are_inputs_then_links():
    assert small_graph().node("c.n").sensors == ("c.ir", "node:c.n2")


@pytest.mark.parametrize("text", ["not json", "[]", '{"schema_version": 1}', '{"schema_version": 1, "boards": 3}'])
def test_malformed_graph_json_is_a_value_error(text):
    with pytest.raises(ValueError):
        Graph.from_json(text)
