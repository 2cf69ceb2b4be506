"""The language docs stay true: tutorial files compile, every parameter is documented."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sculptor.lang import compile_source
from sculptor.lang.cbla_params import ALIASES, SPECS, STRUCTURED
from sculptor.lang.schemas import SCHEMAS

DOCS = Path(__file__).parents[2] / "docs"
TUTORIAL = (DOCS / "tutorial.md").read_text()
REFERENCE = (DOCS / "language.md").read_text()
BLOCKS = re.findall(r"```sculpt\n(.*?)```", TUTORIAL, re.S)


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


@pytest.mark.parametrize("kind,option", sorted({(k, o.name) for k, opts in SCHEMAS.items() for o in opts}))
def test_every_declaration_option_is_documented(kind: str, option: str):
    assert f"`{option}`" in REFERENCE, f"{kind}.{option}"
