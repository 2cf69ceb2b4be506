"""Resolution: templates with parameters, repetition, interpolated names,
includes, link arrows, scopes and defaults chosen from the header."""

from sculptor.lang import compile_file, compile_source

UNIT = """
template unit(j, gain = 0.05) {
    ambient_light als { pin = "A{j}" }
    high_power_led led { pin = "pwm{j}" }
    led_driver drv { drives = led  rate = gain }
    node n : light { output = drv  inputs = [als] }
}
"""


def compile_ok(src, **kw):
    r = compile_source(src, "r.sculpt", **kw)
    assert r.ok, [(d.code, d.message) for d in r.diagnostics]
    return r.graph


def test_template_repeat_and_interpolated_names():
    g = compile_ok("board b { }\n" + UNIT + 'repeat j in 0..2 { use unit(j = j, gain = 0.1 * (j + 1)) as "u{j}" }')
    assert [n.name for n in g.nodes] == ["u0.n", "u1.n", "u2.n"]
    assert [d.params["rate"] for d in g.drivers] == [0.1, 0.2, 0.30000000000000004]
    assert [d.pin for d in g.devices if d.kind == "ambient_light"] == ["A0", "A1", "A2"]


def test_use_without_alias_expands_in_place_inside_a_cluster():
    g = compile_ok(UNIT + "cluster c1 { board b { }  use unit(3) }")
    assert [n.name for n in g.nodes] == ["c1.n"]
    assert g.node("c1.n").cluster == "c1" and g.device("c1.als").board == "c1.b"


def test_link_arrows_both_ways_and_lists():
    g = compile_ok("board b { }\n" + UNIT + 'repeat j in 0..3 { use unit(j) as "u{j}" }\n'
                   "links s { u0.n -> u1.n  u2.n <-> u3.n  u0.n <- u2.n, u3.n }")
    pairs = {(lk.source, lk.destination) for lk in g.links}
    assert pairs == {("u0.n", "u1.n"), ("u2.n", "u3.n"), ("u3.n", "u2.n"), ("u2.n", "u0.n"), ("u3.n", "u0.n")}


def test_header_chooses_links_and_profile_and_options_override():
    src = ('sculpture "x" { default_links = b  default_profile = p }\nboard bb { }\n' + UNIT
           + 'repeat j in 0..1 { use unit(j) as "u{j}" }\nlinks a { u0.n -> u1.n }\nlinks b { u1.n -> u0.n }\n'
           + "profile p { nu = 0.0003 }\nprofile q { nu = 0.0004 }")
    g = compile_ok(src)
    assert (g.sculpture, g.link_set, g.profile) == ("x", "b", "p")
    assert [(lk.source, lk.destination) for lk in g.links] == [("u1.n", "u0.n")]
    assert g.nodes[0].cbla["sensitivity"] == 0.0003
    g = compile_ok(src, links="a", profile="q")
    assert [(lk.source, lk.destination) for lk in g.links] == [("u0.n", "u1.n")]
    assert g.nodes[0].cbla["sensitivity"] == 0.0004


def test_unknown_link_set_on_the_command_line():
    r = compile_source("board b { }\nlinks spatial { }", "r.sculpt", links="spatail")
    (d,) = [d for d in r.diagnostics if d.is_error]
    assert d.code == "E213" and "Did you mean 'spatial'?" in d.hint


def test_include_relative_to_the_including_file(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "unit.sculpt").write_text(UNIT)
    (tmp_path / "main.sculpt").write_text('include "parts/unit.sculpt"\nboard b { }\nuse unit(0) as u\n')
    r = compile_file(str(tmp_path / "main.sculpt"))
    assert r.ok and [n.name for n in r.graph.nodes] == ["u.n"]
    assert r.graph.node("u.n").span.file.endswith("unit.sculpt")


def test_units_convert_to_seconds_and_levels():
    g = compile_ok("board b { }\nir_proximity ir { }\nsma_wire w { max_on_time = 1500 ms  cooldown = 0.2 min  max_level = 80 % }\n"
                   "sma_controller c { drives = w }\nnode n : half_fin { output = c  inputs = [ir]  period = 0.25 Hz }")
    w = g.device("w").sma
    assert (w.max_on_time, w.cooldown, w.max_level) == (1.5, 12.0, 0.8)
    assert g.node("n").period == 4.0
    assert g.drivers[0].params["max_level"] == 0.8   # the controller inherits the wire's limit


def test_channels_of_an_accelerometer():
    g = compile_ok("board b { }\naccelerometer acc { address = 0x53 }\nhigh_power_led led { }\nled_driver d { drives = led }\n"
                   "node n { output = d  inputs = [acc.x, acc.z] }")
    assert [c.name for c in g.channels if c.device == "acc"] == ["acc.x", "acc.y", "acc.z"]
    assert g.device("acc").address == 0x53 and g.node("n").inputs == ("acc.x", "acc.z")
