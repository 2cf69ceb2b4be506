"""No input, however broken, produces a traceback: binary garbage, empty
files, huge files, deep nesting, a directory, unreadable paths."""

import os
import random

import pytest

from sculptor.lang import compile_file, compile_source


def assert_clean_failure(result, code=None):
    assert result.graph is None
    assert result.diagnostics
    assert all(d.code != "E999" for d in result.diagnostics)
    if code:
        assert result.diagnostics[0].code == code


def test_binary_garbage(tmp_path):
    rng = random.Random(1)
    path = tmp_path / "garbage.sculpt"
    path.write_bytes(bytes(rng.randrange(256) for _ in range(4096)))
    assert_clean_failure(compile_file(str(path)), "E001")


def test_nul_bytes_in_utf8(tmp_path):
    path = tmp_path / "nul.sculpt"
    path.write_bytes(b"board b { }\n\x00\x00")
    r = compile_file(str(path))
    assert_clean_failure(r, "E001")
    assert (r.diagnostics[0].span.line, r.diagnostics[0].span.col) == (2, 1)


def test_empty_file_is_a_warning_not_a_crash(tmp_path):
    path = tmp_path / "empty.sculpt"
    path.write_text("")
    r = compile_file(str(path))
    assert r.ok and [d.code for d in r.diagnostics] == ["W303"]
    assert r.graph is not None and r.graph.nodes == ()


def test_ten_megabyte_file(tmp_path):
    path = tmp_path / "big.sculpt"
    path.write_text("# padding\n" * (1024 * 1024))
    assert_clean_failure(compile_file(str(path)), "E002")


@pytest.mark.parametrize("opener,closer", [("(", ")"), ("[", "]"), ("{", "}")])
def test_deep_nesting(opener, closer):
    src = "x = " + opener * 5000 + "1" + closer * 5000
    assert_clean_failure(compile_source(src, "deep.sculpt"), "E004")


def test_deep_but_allowed_nesting_of_arithmetic():
    src = "board b { protocol = " + "(" * 60 + "1" + ")" * 60 + " }"
    r = compile_source(src, "ok.sculpt")
    assert all(d.code != "E999" for d in r.diagnostics)


def test_directory_and_missing_file(tmp_path):
    assert_clean_failure(compile_file(str(tmp_path)), "E003")
    assert_clean_failure(compile_file(str(tmp_path / "nope.sculpt")), "E003")


def test_random_printable_noise_never_raises():
    rng = random.Random(7)
    alphabet = "abc xyz{}[]()=,.:;<->#\"\n0123456789%s"
    for _ in range(200):
        src = "".join(rng.choice(alphabet) for _ in range(rng.randrange(1, 200)))
        r = compile_source(src, "noise.sculpt")
        assert all(d.code != "E999" for d in r.diagnostics), src


def test_repeat_too_large_is_refused():
    r = compile_source("repeat i in 0..10000000 { board \"b{i}\" { } }", "r.sculpt")
    assert_clean_failure(r, "E212")


def test_unreadable_file(tmp_path):
    path = tmp_path / "secret.sculpt"
    path.write_text("board b { }")
    os.chmod(path, 0)
    try:
        r = compile_file(str(path))
        if os.geteuid() != 0:  # root can read anything; then it simply compiles
            assert_clean_failure(r, "E003")
        else:
            assert all(d.code != "E999" for d in r.diagnostics)
    finally:
        os.chmod(path, 0o644)


@pytest.mark.parametrize("value", ["1e999", "1e300 * 1e300", "-1e999"])
def test_infinite_numbers_are_refused_so_the_graph_stays_valid_json(value):
    r = compile_source(f"board b {{ }}\nambient_light a {{ position = ({value}, 0) }}", "inf.sculpt")
    assert_clean_failure(r, "E212")


def test_mutated_examples_compile_or_fail_cleanly_and_serialise():
    import re
    from pathlib import Path

    rng = random.Random(3)
    examples = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.sculpt"))
    sources = [p.read_text(encoding="utf-8") for p in examples]
    assert len(sources) >= 4
    for _ in range(60):
        toks = re.findall(r'\s+|"[^"\n]*"|\w+|.', rng.choice(sources))
        j = rng.randrange(len(toks))
        toks[j] = rng.choice(["", "0", "-1", "{", "}", "=", "->", "%", "Hz", "1e999", toks[rng.randrange(len(toks))]])
        r = compile_source("".join(toks), "mutant.sculpt")
        assert all(d.code != "E999" for d in r.diagnostics)
        if r.graph is not None:
            r.graph.to_json()


WRONG_VALUES = ['5 %', '"x"', '[a, 3]', 'a.b', 'f(1)', '(1, 2)', '0..1', '-3']
OPTION_BASE = """board b { %(board)s }
ambient_light als { %(ambient_light)s }
sma_wire w { %(sma_wire)s }
sma_controller c { drives = w %(sma_controller)s }
high_power_led led { %(high_power_led)s }
led_driver drv { drives = led %(led_driver)s }
average avg { reads = als %(average)s }
cluster cl { board cb { } ir_proximity ir { } vibration_motor m { } led_driver md { drives = m }
    node r : reflex { output = md  inputs = [ir]  prescribed { when ir > 1 { set 1 } } }
    activity act { %(activity)s } }
node n : half_fin { output = c  inputs = [als] cbla { %(cbla)s } prescribed { %(pres)s } }
node l : light { %(node)s }
"""


def test_odd_values_for_every_option_never_crash_the_compiler():
    from sculptor.lang.cbla_params import NAMES
    from sculptor.lang.schemas import SCHEMAS, schema

    kinds = ["board", "ambient_light", "sma_wire", "sma_controller", "high_power_led", "led_driver", "average", "activity"]
    cases = [{k: f"{o.name} = {v}"} for k in kinds for o in schema(k) for v in WRONG_VALUES]
    cases += [{"node": f"output = drv  {o.name} = {v}" if o.name != "output" else f"output = {v}"}
              for o in SCHEMAS["node"] for v in WRONG_VALUES]
    cases += [{"cbla": f"{name} = {v}"} for name in NAMES for v in WRONG_VALUES]
    cases += [{"pres": t.format(v=v)} for v in WRONG_VALUES for t in (
        "when als > {v} {{ set 1 }}", "when als > 1 {{ pulse {v}, on {v}, off 1 }}",
        "random(every = {v}, neighbours = {v}) {{ set 1 }}", "otherwise {{ ramp {v}, rate {v} }}")]
    for case in cases:
        fields = {k: "" for k in kinds + ["cbla", "pres"]}
        fields["node"] = "output = drv  inputs = [avg]"
        fields.update(case)
        r = compile_source(OPTION_BASE % fields, "options.sculpt")  # some values are valid for some options
        assert all(d.code != "E999" for d in r.diagnostics), (case, [d.message for d in r.diagnostics])
