"""Diagnostics: exact positions, the rendered form (file:line:col, source
line, caret, hint), "did you mean", and that all problems are reported in one run."""

from sculptor.lang import compile_source, parse_source, render_diagnostics
from sculptor.lang.parse import ParseError

HEAD = """board b { }
ambient_light als { }
high_power_led led { }
led_driver drv { drives = led }
"""


def diags(src: str, path: str = "t.sculpt"):
    return compile_source(src, path).diagnostics


def test_rendered_form_has_location_source_line_caret_and_hint():
    src = HEAD + "node light : light { output = drv  inputs = [alss] }\n"
    result = compile_source(src, "t.sculpt")
    text = render_diagnostics(result.diagnostics, result.sources)
    assert text == (
        "t.sculpt:5:46: error[E207]: 'alss' is not declared.\n"
        "  node light : light { output = drv  inputs = [alss] }\n"
        "                                               ^^^^\n"
        "  hint: Declare it, or check the spelling. Did you mean 'als'?\n"
    )


def test_misspelt_option_suggests_the_option():
    (d,) = diags(HEAD + "node n : light { output = drv  inputs = [als]  perido = 1 s }\n")
    assert (d.code, d.span.line, d.span.col) == ("E209", 5, 48)
    assert "Did you mean 'period'?" in d.hint


def test_misspelt_cbla_parameter_suggests_the_parameter():
    (d,) = diags(HEAD + "node n : light { output = drv  inputs = [als]  cbla { zoom_candidate = 5 } }\n")
    assert (d.code, d.span.line, d.span.col) == ("E209", 5, 55)
    assert "Did you mean 'zoom_candidates'?" in d.hint


def test_misspelt_unit_after_a_space_is_named_with_the_closest_unit():
    # The parser itself only fails at the next statement's '='.
    (d,) = diags(HEAD + "node n : light {\n  output = drv\n  period = 50 mss\n  samples = 1\n}\n")
    assert (d.code, d.span.line, d.span.col) == ("E107", 7, 15)
    assert d.hint.endswith("did you mean 50 ms?")
    (d,) = diags(HEAD + "node n : light { output = drv  period = 2 hz }\n")
    assert d.code == "E107" and d.hint.endswith("did you mean 2 Hz?")


def test_cbla_parameter_written_as_node_option_is_explained():
    (d,) = diags(HEAD + "node n : light { output = drv  inputs = [als]  rel_window = 5 }\n")
    assert d.code == "E209" and "cbla { }" in d.message


def test_all_problems_of_a_pass_are_reported_together():
    src = HEAD + (
        "node a : light { output = drv  inputs = [als]  period = 0 s }\n"
        "node c : light { output = drv  inputs = [nope] }\n"
        "node d : ligth { output = drv }\n"
    )
    got = [(d.code, d.span.line, d.span.col) for d in diags(src)]
    assert ("E307", 5, 57) in got       # period must be > 0
    assert ("E207", 6, 42) in got       # nope undefined
    assert ("E208", 7, 1) in got        # node kind misspelt
    assert [c for c, *_ in got].count("E302") >= 1  # drv written by several nodes


def test_syntax_error_position_and_plain_expected_words():
    try:
        parse_source('board b { serial = "1" }\nnode n : light { output drv }\n', "s.sculpt")
    except ParseError as exc:
        (d,) = exc.diagnostics
    # `output drv` reads as a declaration of kind output named drv, so '}' is unexpected
    assert (d.code, d.span.line, d.span.col) == ("E101", 2, 29)
    assert d.message == "Unexpected '}'."
    assert d.hint == "Expected ':', '{'."


def test_unclosed_bracket_points_at_the_opening():
    try:
        parse_source("cluster c {\n  node n {\n    period = 1 s\n  }\n", "u.sculpt")
    except ParseError as exc:
        (d,) = exc.diagnostics
    assert (d.code, d.span.line, d.span.col) == ("E103", 1, 11)


def test_wrong_arrow_is_named():
    for arrow in ("=>", "-->", ">"):
        try:
            parse_source(f"links s {{\n  a {arrow} b\n}}\n", "a.sculpt")
        except ParseError as exc:
            (d,) = exc.diagnostics
        assert d.code == "E105", arrow
        assert (d.span.line, d.span.col) == (2, 5)


def test_ast_keeps_spans():
    f = parse_source('board teensy { serial = "1" }\n\nnode n : light {\n  period = 5 s\n}\n', "p.sculpt")
    board, node = f.items
    assert (board.span.line, board.span.col, board.span.end_line, board.span.end_col) == (1, 1, 1, 30)
    assert (node.name.span.line, node.name.span.col) == (3, 6)
    prop = node.body[0]
    assert (prop.key_span.line, prop.key_span.col, prop.value.span.col, prop.value.unit) == (4, 3, 12, "s")


def test_comments_are_kept_for_the_formatter():
    f = parse_source('# top\nboard b { serial = "#1" }  # after\n', "c.sculpt")
    assert [(c.text, c.span.line, c.span.col) for c in f.comments] == [("# top", 1, 1), ("# after", 2, 28)]


def test_diagnostics_are_ordered_by_position():
    src = HEAD + "node z : light { output = drv  inputs = [q2] }\nnode y : light { output = led  inputs = [q1] }\n"
    lines = [(d.span.line, d.span.col) for d in diags(src)]
    assert lines == sorted(lines)


def test_rendering_never_echoes_control_characters(tmp_path):
    from sculptor.lang import compile_file

    path = tmp_path / "bin.sculpt"
    path.write_bytes(b"\x1b[31m\x07\xff\xfe garbage")
    r = compile_file(str(path))
    text = render_diagnostics(r.diagnostics, r.sources)
    assert "E001" in text and "\x1b" not in text and "\x07" not in text


# --------------------------------------- what the consoles print is the text
# rich used to turn `file.sculpt:100:` into `file.sculpt💯` and `:fire:` in an
# echoed source line into 🔥, moving the caret (issue 18, defect 1).

from sculptor.cli.console import err, out, report  # noqa: E402
from sculptor.graph import Span  # noqa: E402
from sculptor.lang.diagnostics import MAX_SHOWN, Diagnostic, error, warning  # noqa: E402

TRAPS = ("# :smile: :fire: :100:", "# [bold]loud[/bold] [red]", "# a \\ back\\slash \\[bold]")


def _printed(console, text: str) -> str:
    with console.capture() as cap:
        console.print(text, end="")
    return cap.get()


def test_every_line_number_and_every_trap_is_printed_as_it_is():
    lines = [f"board b{n} {{ pin = 1 }}  {TRAPS[n % 3]}" for n in range(1, 2001)]
    sources = {"f.sculpt": "\n".join(lines) + "\n"}
    for n in range(1, 2001):
        d = error("E209", f"'pin' is not an option of board b{n}.", "Remove it [bold]now[/bold] :smile:",
                  Span("f.sculpt", n, 11 + len(str(n)), n, 14 + len(str(n))))
        text = render_diagnostics([d], sources)
        assert text.startswith(f"f.sculpt:{n}:{11 + len(str(n))}: error[E209]")
        assert lines[n - 1] in text
        with err.capture() as cap:
            report([d], sources)
        assert cap.get() == text, n
    assert _printed(out, "[bold]x[/bold] :fire: \\") == "[bold]x[/bold] :fire: \\"


def test_the_caret_stays_under_the_word_after_an_emoji_code(tmp_path):
    from click.testing import CliRunner

    from sculptor.cli import main

    lines = ["# filler"] * 1233 + ['board b { pin = 1 }  # :fire: [bold] \\ :smile:']
    lines[99] = 'board a { pin = 1 }  # :fire: [bold] \\ :100:'
    path = tmp_path / "e.sculpt"
    path.write_text("\n".join(lines) + "\n")
    r = CliRunner().invoke(main, ["validate", str(path)])
    text = r.stderr
    assert f"{path}:100:11: error[E209]" in text and f"{path}:1234:11: error[E209]" in text
    assert "  board a { pin = 1 }  # :fire: [bold] \\ :100:\n            ^^^\n" in text
    assert not any(ord(ch) > 0x2000 for ch in text)


# ------------------------------------------------- a cap on what is shown

def _inputless(n: int) -> str:
    return "board b { }\n" + "".join(f"led l{i} {{ }}\nnode n{i} {{ output = l{i}  cbla {{ }} }}\n" for i in range(n))


def test_only_the_first_diagnostics_are_shown_then_a_count():
    result = compile_source(_inputless(120), "many.sculpt")
    errors = [d for d in result.diagnostics if d.code == "E310"]
    assert len(errors) == 120
    text = render_diagnostics(result.diagnostics, result.sources)
    assert text.count("error[E310]") == MAX_SHOWN == 50
    assert text.splitlines()[-1].startswith(f"... and {len(result.diagnostics) - 50} more errors, not shown")
    assert render_diagnostics(result.diagnostics, result.sources, limit=None).count("error[E310]") == 120


def test_the_count_names_errors_and_warnings():
    span = Span("w.sculpt", 1, 1, 1, 2)
    diags = [error("E307", "x", "", span)] * 3 + [warning("W301", "y", "", span)] * 2
    assert render_diagnostics(diags, limit=1).splitlines()[-1].startswith("... and 2 more errors and 2 more warnings,")


def test_validate_caps_the_text_and_json_keeps_every_diagnostic(tmp_path):
    import json

    from click.testing import CliRunner

    from sculptor.cli import main

    path = tmp_path / "many.sculpt"
    path.write_text(_inputless(300))
    runner = CliRunner()
    text = runner.invoke(main, ["validate", str(path)])
    assert text.exit_code == 1 and text.stderr.count("error[E310]") == 50
    assert "more errors, not shown" in text.stderr
    data = runner.invoke(main, ["validate", "--format", "json", str(path)])
    items = json.loads(data.stdout)
    assert data.exit_code == 1 and sum(d["code"] == "E310" for d in items) == 300
    assert set(items[0]) == {"code", "severity", "message", "hint", "file", "line", "col", "end_line", "end_col", "option"}
    assert (items[0]["line"], items[0]["col"], items[0]["end_col"]) == (3, 24, 32)


# --------------------------------------------------------- smaller ones

def test_a_sculpture_without_nodes_is_warned_about_with_its_file():
    (d,) = compile_source('sculpture "empty"\n', "empty.sculpt").diagnostics
    assert (d.code, d.span.file, d.span.line, d.span.col) == ("W303", "empty.sculpt", 1, 1)
    assert render_diagnostics([d], {"empty.sculpt": 'sculpture "empty"\n'}).startswith("empty.sculpt:1:1: warning[W303]")


def test_an_empty_repeat_range_is_warned_about():
    r = compile_source('board b { }\nrepeat j in 3..0 { led "l{j}" { } }\n', "r.sculpt")
    w = [d for d in r.diagnostics if d.code == "W304"]
    assert [(d.span.line, d.span.col, d.span.end_col) for d in w] == [(2, 13, 17)]
    assert "3..0 is empty" in w[0].message and "0..3" in w[0].hint


def test_an_unclosed_string_says_so():
    for src in ('board b { serial = "abc }\n', 'board b { serial = "abc\n}\n', 'x = "abc'):
        try:
            parse_source(src, "s.sculpt")
        except ParseError as exc:
            (d,) = exc.diagnostics
        assert (d.code, d.span.line, d.span.col) == ("E103", 1, src.index('"') + 1), src
        assert d.message == "This string is not closed before the end of its line."


def test_start_hybrid_needs_cbla_and_a_when_rule_and_names_the_place():
    from sculptor.lang import compile_source

    src = ('board b { }\nir_proximity ir { pin = "A0" range = 0..4095 }\nled l { pin = "pwm0" }\nled k { pin = "pwm1" }\n'
           'node n : generic {\n    output = l\n    inputs = [ir]\n    start = hybrid\n}\n'
           'node m : generic {\n    output = k\n    inputs = [ir]\n    start = hybrid\n    prescribed { otherwise { off } }\n}\n')
    found = [(d.code, d.span.line, d.span.col, d.message) for d in compile_source(src, "h.sculpt").diagnostics]
    assert found == [
        ("E310", 8, 13, "Node n starts with hybrid but has no 'when' rule in a 'prescribed { }' block to react with."),
        ("E310", 13, 13, "Node m starts with hybrid but has no 'cbla { }' block."),
    ]
    ok = src.replace("    start = hybrid\n}", "    start = hybrid\n    cbla { }\n    prescribed { when ir > 1000 { set 100 % } }\n}", 1)
    ok = ok.replace("    start = hybrid\n    prescribed { otherwise { off } }", "    start = hybrid\n    cbla { }\n"
                    "    prescribed { when ir > 900 { set 50 % } }")
    result = compile_source(ok, "h.sculpt")
    assert not result.diagnostics and {n.start_engine for n in result.graph.nodes} == {"hybrid"}
