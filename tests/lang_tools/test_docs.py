"""The language docs stay true: tutorial files compile, every parameter is documented."""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from click.testing import CliRunner

from sculptor.cli import main
from sculptor.lang import codes, compile_source
from sculptor.lang.grammar import keywords
from sculptor.lang.cbla_params import ALIASES, SPECS, STRUCTURED
from sculptor.lang.schemas import declaration_kinds, schema
from tests.conftest import require

ROOT = Path(__file__).parents[2]
DOCS = ROOT / "docs"
REFERENCE = (DOCS / "language.md").read_text()


# ------------------------------------------------------ every example is true
# Each ```sculpt block of the language reference and the tutorial compiles,
# unless a ```console block after it shows what sculptor says about it: then
# the commands there give exactly that output. `<!-- edit: A => B -->` before
# a console block changes the file first (the tutorial's typo).

FENCE = re.compile(r"^```(\w+)(?: (\S+))?\n(.*?)^```$|<!-- edit: (.*?) => (.*?) -->", re.S | re.M)


@dataclass
class Example:
    doc: str
    name: str
    text: str
    console: list[tuple[list[tuple[str, str]], str]] = field(default_factory=list)

    def __str__(self) -> str:
        return f"{self.doc}:{self.name}"


def _examples(doc: str) -> list[Example]:
    found: list[Example] = []
    edits: list[tuple[str, str]] = []
    for m in FENCE.finditer((DOCS / doc).read_text()):
        kind, name, body, old, new = m.groups()
        if old is not None:
            edits.append((old, new))
        elif kind == "sculpt":
            found.append(Example(doc, name or f"example-{len(found) + 1}.sculpt", body))
        elif kind == "console":
            found[-1].console.append((edits, body))
            edits = []
    return found


EXAMPLES_IN_DOCS = _examples("language.md") + _examples("tutorial.md")
BLOCKS = [e.text for e in _examples("tutorial.md")]


def test_the_docs_have_their_examples():
    assert sum(e.doc == "language.md" for e in EXAMPLES_IN_DOCS) >= 10
    assert sum(bool(e.console) for e in EXAMPLES_IN_DOCS) >= 4


@pytest.mark.parametrize("example", EXAMPLES_IN_DOCS, ids=str)
def test_every_documented_example_compiles_or_says_what_the_doc_says(example: Example, tmp_path, monkeypatch):
    if not example.console:
        result = compile_source(example.text, example.name)
        errors = [f"{d.code} {d.message}" for d in result.diagnostics if d.is_error]
        assert result.graph is not None and not errors, errors
        return
    monkeypatch.chdir(tmp_path)
    for edits, session in example.console:
        text = example.text
        for old, new in edits:
            assert old in text, old
            text = text.replace(old, new)
        (tmp_path / example.name).write_text(text)
        for command, expected in _commands(session):
            if "--format png" in command:
                require("dot")
            result = CliRunner().invoke(main, shlex.split(command)[1:])
            assert result.output == expected, command


def _commands(session: str) -> list[tuple[str, str]]:
    """(command, what it prints) for each `$ sculptor ...` line of a console block."""
    out: list[tuple[str, str]] = []
    for line in session.splitlines(keepends=True):
        if line.startswith("$ "):
            out.append((line[2:].strip(), ""))
        else:
            out[-1] = (out[-1][0], out[-1][1] + line)
    return out


def test_the_tutorial_has_its_steps():
    assert len(BLOCKS) >= 6


@pytest.mark.parametrize("step", range(len(BLOCKS)))
def test_every_tutorial_file_compiles(step: int):
    result = compile_source(BLOCKS[step], f"tutorial-step-{step + 1}.sculpt")
    errors = [f"{d.code} {d.message}" for d in result.diagnostics if d.is_error]
    assert result.graph is not None and not errors, errors


def test_the_last_tutorial_file_is_one_cluster_of_fifteen_nodes():
    graph = compile_source(BLOCKS[-1], "garden.sculpt").graph
    assert len(graph.nodes) == 15
    assert [c.name for c in graph.clusters] == ["c1"]
    assert len(graph.links) == 12


@pytest.mark.parametrize("name", sorted(set(SPECS) | set(ALIASES) | set(STRUCTURED)))
def test_every_cbla_parameter_is_documented(name: str):
    assert f"`{name}`" in REFERENCE


@pytest.mark.parametrize("kind,option", sorted({(k, o.name) for k in declaration_kinds() for o in schema(k)}))
def test_every_declaration_option_is_documented(kind: str, option: str):
    assert f"`{option}`" in REFERENCE, f"{kind}.{option}"


# ---------------------------------------------------- generated from the code
# The error-code and unit tables are written by sculptor/doctables.py and
# checked with every other generated table by tests/test_doctables.py.

def test_every_code_the_compiler_emits_is_in_the_registry():
    source = "\n".join(p.read_text() for p in (ROOT / "sculptor").rglob("*.py"))
    used = set(re.findall(r'"([EW]\d{3})"', source))
    assert used == set(codes.CODES), (used - set(codes.CODES), set(codes.CODES) - used)


def test_the_keywords_the_reference_lists_are_the_grammars():
    listed = re.search(r"The keywords `([a-z ]+)`", " ".join(REFERENCE.split())).group(1).split()
    assert sorted(listed) == sorted(keywords())
    (d,) = compile_source("board b { }\nled links { }\n", "k.sculpt").diagnostics
    assert (d.code, d.span.line, d.span.col) == ("E212", 2, 5) and "keyword" in d.message
