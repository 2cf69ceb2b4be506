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
