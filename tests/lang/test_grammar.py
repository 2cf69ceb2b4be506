"""The grammar file: one source of truth, shipped in the package, cached parse tables."""

from pathlib import Path

import platformdirs

from sculptor.lang import grammar

ROOT = Path(__file__).resolve().parents[2]


def test_packaged_grammar_is_the_checkout_grammar():
    assert grammar.grammar_text() == (ROOT / "grammar" / "sculpt.lark").read_text(encoding="utf-8")
    assert (ROOT / "sculptor" / "grammar" / "sculpt.lark").resolve() == (ROOT / "grammar" / "sculpt.lark").resolve()


def test_terminals_and_rules_in_separate_sections():
    text = grammar.grammar_text()
    rules, terminals = text.index("// Rules"), text.index("// Terminals")
    assert rules < terminals
    assert "ARROW:" in text[terminals:] and "ARROW:" not in text[:terminals]


def test_parse_tables_cached_in_the_user_cache_directory():
    path = grammar._cache_file(grammar.grammar_text())
    assert path.startswith(platformdirs.user_cache_dir("sculptor"))
    grammar.parser()
    assert Path(path).exists()


def test_cache_key_changes_with_the_grammar():
    assert grammar._cache_file("a: b") != grammar._cache_file("a: c")
