"""The docs' generated tables are the code's tables as they are now (python -m sculptor.doctables rewrites them)."""

from __future__ import annotations

import re

import pytest

from sculptor import doctables, units
from sculptor.cbla.params import PARAMETERS
from sculptor.contracts.ticks import FIELDS
from sculptor.lang.codes import CODES

PAGES = sorted(doctables.DOCS.glob("*.md"))


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_generated_table_is_up_to_date(page):
    text = page.read_text()
    assert doctables.regenerate(text) == text, f"stale tables in {page.name}: run python -m sculptor.doctables"


def test_every_table_appears_in_the_docs():
    used = {name for page in PAGES for name in re.findall(r"<!-- generated: ([^>]+?) -->", page.read_text())}
    assert used == set(doctables.TABLES)


def test_every_parameter_and_every_tick_column_has_its_row():
    language = "".join(doctables.cbla_language(s) for s in {p.section for p in PARAMETERS})
    for p in PARAMETERS:
        assert f"| `{p.name}` |" in language and f"| `{p.name}` |" in doctables.cbla_engine(), p.name
    assert [f"`{f.name}`" for f in FIELDS] == re.findall(r"^\| (`\w+`) \|", doctables.tick_columns(), re.M)[1:]


def test_the_language_reference_has_a_row_per_code_and_per_unit():
    assert re.findall(r"^\| ([EW]\d{3}) \|", doctables.TABLES["error-codes"](), re.M) == list(CODES)
    assert re.findall(r"^\| `([^`]+)` \|", doctables.TABLES["units"](), re.M) == [u.symbol for u in units.UNITS]


def test_a_stale_table_is_found_and_rewritten(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("before\n<!-- generated: cbla-defaults -->\n| old |\n<!-- end generated -->\nafter\n")
    assert doctables.main([str(tmp_path), "--check"]) == 1
    assert doctables.main([str(tmp_path)]) == 0
    assert page.read_text() == "before\n<!-- generated: cbla-defaults -->\n" + doctables.cbla_defaults() + \
        "<!-- end generated -->\nafter\n"
    assert doctables.stale(tmp_path) == []
