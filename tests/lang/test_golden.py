"""Golden files: the canonical JSON of every example, compared exactly.

To regenerate on purpose (after a deliberate change to the language, the
defaults or the graph), run

    SCULPTOR_REGEN_GOLDEN=1 python -m pytest tests/lang/test_golden.py

and review the diff of tests/golden/ before committing it.
"""

import os
from pathlib import Path

import pytest

from sculptor.graph import Graph
from sculptor.lang import compile_file

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"
CASES = [
    ("single_light", None, None),
    ("single_light", None, "thesis_2015"),
    ("multi_node", None, None),
    ("prescribed", None, None),
    ("testbed", None, None),
    ("testbed", "random_mode", "low_sensitivity"),
]


def golden_name(example: str, links: str | None, profile: str | None) -> str:
    return ".".join([example] + [x for x in (links, profile) if x]) + ".json"


@pytest.mark.parametrize("example,links,profile", CASES, ids=lambda x: str(x))
def test_example_matches_golden(example, links, profile, monkeypatch):
    monkeypatch.chdir(ROOT)
    result = compile_file(f"examples/{example}.sculpt", links=links, profile=profile)
    assert result.ok, [d.message for d in result.diagnostics]
    text = result.graph.to_json()
    target = GOLDEN / golden_name(example, links, profile)
    if os.environ.get("SCULPTOR_REGEN_GOLDEN") == "1":
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")
    assert target.exists(), f"missing {target}; regenerate with SCULPTOR_REGEN_GOLDEN=1"
    assert text == target.read_text(encoding="utf-8")
    assert Graph.from_json(text) == result.graph


def test_every_example_has_a_golden_case():
    examples = {p.stem for p in (ROOT / "examples").glob("*.sculpt")}
    assert examples <= {c[0] for c in CASES}
