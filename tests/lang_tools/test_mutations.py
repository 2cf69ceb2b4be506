"""Property: no input, however broken, makes the compiler raise.

Mutates the shipped examples (delete, duplicate and swap tokens, insert
random bytes) and asserts that compiling returns a result whose
diagnostics explain any failure, and never raises.
"""

from __future__ import annotations

import re
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sculptor.lang import compile_source

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.sculpt"))
TOKEN = re.compile(r"\s+|[A-Za-z_][\w.]*|\d+(?:\.\d+)?|\S")


def _tokens(path: Path) -> list[str]:
    return TOKEN.findall(path.read_text())


SOURCES = {p.name: _tokens(p) for p in EXAMPLES}


@st.composite
def mutated(draw: st.DrawFn) -> str:
    name = draw(st.sampled_from(sorted(SOURCES)))
    tokens = list(SOURCES[name])
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(tokens) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "bytes"]))
        if op == "delete":
            del tokens[i]
        elif op == "duplicate":
            tokens.insert(i, tokens[i])
        elif op == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        else:
            junk = draw(st.binary(min_size=1, max_size=8)).decode("latin-1")
            tokens.insert(i, junk)
        if not tokens:
            break
    return "".join(tokens)


def _check(text: str) -> None:
    result = compile_source(text, "mutant.sculpt")
    errors = [d for d in result.diagnostics if d.severity == "error"]
    # Either it compiled to a graph, or every failure is explained.
    assert (result.graph is not None) != bool(errors)
    for d in result.diagnostics:
        assert d.code and d.message


def test_examples_exist():
    assert len(EXAMPLES) >= 4, EXAMPLES


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_examples_never_raise(text: str) -> None:
    _check(text)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=2000))
def test_binary_garbage_never_raises(data: bytes) -> None:
    _check(data.decode("utf-8", errors="surrogateescape"))


def test_pathological_inputs_never_raise():
    for text in ["", "\x00" * 100, "{" * 5000, "sculpture x {" + "}" * 5000, "a" * 10_000_000]:
        _check(text)
