"""The four-cluster test bed compiles to the structure of the facts file."""

import os
from collections import Counter
from pathlib import Path

import pytest

from sculptor.lang import compile_file

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def graphs():
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        return {links: compile_file("examples/testbed.sculpt", links=links).graph for links in ("spatial", "random_mode")}
    finally:
        os.chdir(cwd)


def test_sixty_nodes_fifteen_per_cluster(graphs):
    g = graphs["spatial"]
    assert len(g.nodes) == 60
    assert [len(c.nodes) for c in g.clusters] == [15, 15, 15, 15]
    assert Counter(n.kind for n in g.nodes) == {"light": 12, "half_fin": 24, "reflex": 24}
    assert [c.boards for c in g.clusters] == [(f"c{i}.teensy",) for i in range(1, 5)]


def test_every_node_has_cbla_and_prescribed_rules(graphs):
    for n in graphs["spatial"].nodes:
        assert n.cbla is not None and n.prescribed is not None and n.start_engine == "cbla"


def test_spatial_links_96_inside_and_15_between(graphs):
    g = graphs["spatial"]
    assert len(g.links) == 111
    inside = Counter(lk.source.split(".")[0] == lk.destination.split(".")[0] for lk in g.links)
    assert inside == {True: 96, False: 15}
    pairs = {(lk.source, lk.destination) for lk in g.links}
    # facts file samples: light j <- reflex-m j, reflex-l j; half-fin j-r <- reflex-m (j+1 mod 3)
    assert {("c1.f0.rm", "c1.l0.light"), ("c1.f0.rl", "c1.l0.light"), ("c3.f0.rm", "c3.f2.hf_r")} <= pairs
    assert ("c1.f2.hf_l", "c2.f0.hf_r") in pairs and ("c2.f1.rm", "c1.l2.light") in pairs


def test_random_mode_links(graphs):
    g = graphs["random_mode"]
    assert len(g.links) == 111
    pairs = [(lk.source, lk.destination) for lk in g.links]
    assert len(set(pairs)) == 111
    assert all(s != d for s, d in pairs)
    assert {d for _, d in pairs} == {n.name for n in g.nodes}  # every node got a source
    assert all(lk.link_set == "random_mode" for lk in g.links)


def test_linked_virtual_inputs_match_links(graphs):
    g = graphs["spatial"]
    for n in g.nodes:
        assert n.linked == tuple(sorted(f"node:{lk.source}" for lk in g.links if lk.destination == n.name))


def test_activity_counts_nine_big_outputs_with_the_gaussian(graphs):
    g = graphs["spatial"]
    assert len(g.activities) == 4
    for a in g.activities:
        assert len(a.counted) == 9
        assert (a.peak, a.mean, a.sigma, a.clamp, a.active_above) == (0.5, 4.5, 0.9, (0.0, 0.5), 0.5)


def test_prescribed_rules_of_the_test_bed(graphs):
    g = graphs["spatial"]
    light = g.node("c1.l0.light").prescribed
    (rule,) = light.rules
    assert [(c.input, c.op, c.value) for c in rule.trigger.on] == [("c1.f0.ir_f", ">", 1000.0)]
    assert [(c.input, c.op, c.value) for c in rule.trigger.off] == [("c1.f0.ir_f", "<", 800.0)]
    assert (rule.action.kind, rule.action.level, rule.action.hold) == ("set", 1.0, 3.0)
    assert light.random.probability is None and light.random.neighbour_probability == 0.05
    reflex = g.node("c2.f1.rm").prescribed.rules[0].action
    assert (reflex.kind, reflex.on_time, reflex.off_time) == ("pulse", 1.0, 1.0)
    hf = g.node("c1.f0.hf_l").prescribed.rules[0]
    assert [(c.input, c.op) for c in hf.unless] == [("c1.f0.ir_s", "<"), ("c1.f1.ir_s", ">")]


def test_devices_have_positions_clusters_in_a_row(graphs):
    g = graphs["spatial"]
    assert all(d.position is not None for d in g.devices)
    xs = {c.name: min(d.position[0] for d in g.devices if d.name.startswith(c.name + ".") and d.kind == "ir_proximity")
          for c in g.clusters}
    assert xs == {"c1": 0.0, "c2": 3.0, "c3": 6.0, "c4": 9.0}


def test_half_fins_drive_sma_through_controllers(graphs):
    g = graphs["spatial"]
    kinds = {d.name: d.kind for d in g.devices}
    drivers = {d.name: d for d in g.drivers}
    for n in g.nodes:
        if n.kind == "half_fin":
            assert kinds[n.output] == "sma_wire"
            assert drivers[n.driver].kind == "sma_controller"
            assert drivers[n.driver].params == {"k_heat": 1.0, "k_cool": 0.22, "kp": 12.0, "ki": 0.0001, "max_level": 1.0}
            assert n.period == 5.0 and n.inputs[1:] == (n.inputs[1].rsplit(".", 1)[0] + ".x", n.inputs[1].rsplit(".", 1)[0] + ".y")
