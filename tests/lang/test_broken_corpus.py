"""The broken-file corpus (tests/broken/*.sculpt), jlox style: each file
states its expected diagnostics inline as comments,

    # expect-error: 4:12 E104 A value is missing here.
    # expect-warning: parts/other.sculpt:1:1 W301 ...   (a location in another file)
    # expect-error: - E213 ...                          (no location)

and the compiler must report exactly those (code, position, message) and
nothing else.
"""

import os
import re
from pathlib import Path

import pytest

from sculptor.lang import compile_file

ROOT = Path(__file__).resolve().parents[2]
BROKEN = sorted((ROOT / "tests" / "broken").glob("*.sculpt"))
EXPECT = re.compile(r"#\s*expect-(error|warning):\s*(\S+)\s+([EW]\d{3})\s+(.*)$")


def expectations(path: Path) -> list[tuple[str, str, str, str]]:
    found = []
    rel_dir = os.path.relpath(path.parent, ROOT)
    for line in path.read_text(encoding="utf-8").splitlines():
        m = EXPECT.search(line)
        if m:
            severity, loc, code, message = m.groups()
            if loc != "-" and loc.count(":") == 2:
                file, _, pos = loc.partition(":")
                loc = f"{os.path.normpath(os.path.join(rel_dir, file))}:{pos}"
            elif loc != "-":
                loc = f"{os.path.relpath(path, ROOT)}:{loc}"
            found.append((severity, loc, code, message.strip()))
    return found


def test_corpus_is_not_empty():
    assert len(BROKEN) >= 25


@pytest.mark.parametrize("path", BROKEN, ids=lambda p: p.stem)
def test_broken_file_reports_exactly_its_expected_diagnostics(path, monkeypatch):
    monkeypatch.chdir(ROOT)
    expected = expectations(path)
    assert expected, f"{path.name} states no expected diagnostics"
    result = compile_file(os.path.relpath(path, ROOT))
    got = []
    for d in result.diagnostics:
        loc = f"{d.span.file}:{d.span.line}:{d.span.col}" if d.span else "-"
        got.append((d.severity, loc, d.code, d.message))
    assert sorted(got) == sorted(expected)
    assert all(d.code != "E999" for d in result.diagnostics)
    if any(sev == "error" for sev, *_ in expected):
        assert result.graph is None
