"""`analyze`, `plot` (every kind) and `export` refuse the same damaged logs, with the same message and exit 1.

Found by a user (issue 20): `plot --kind exemplars` drew a figure and exited 0
from a log whose tick pages were damaged, which `analyze` and `export`
refused, because the figure reads only the first ticks, the nodes and the
snapshots. Every reader now checks the whole file first.
"""

from __future__ import annotations

import pytest

from sculptor.analysis.plots import KINDS
from tests.logfaults import copy_of, damage_late_tick_pages, invoke, recorded_run, truncate


@pytest.fixture(scope="module")
def run_log(tmp_path_factory):
    return recorded_run(tmp_path_factory.mktemp("run") / "run.sqlite")


def _commands(log, out):
    yield "analyze", ["analyze", log]
    yield "export", ["export", log, "-o", out / "ticks.csv"]
    for kind in KINDS:
        yield f"plot {kind}", ["plot", log, "--kind", kind, "-o", out / f"{kind}.png"]


@pytest.mark.parametrize("damage", [damage_late_tick_pages, truncate], ids=["pages", "truncated"])
def test_every_reader_refuses_a_damaged_log_alike(run_log, tmp_path, damage):
    ok, out = tmp_path / "ok", tmp_path / "out"
    ok.mkdir()
    out.mkdir()
    for _, args in _commands(run_log, ok):  # the undamaged log: every command works
        assert invoke(*args).exit_code == 0, args
    log = damage(copy_of(run_log, tmp_path / "damaged.sqlite"))
    before = log.read_bytes()
    answers = {}
    for name, args in _commands(log, out):
        result = invoke(*args)
        assert result.exit_code == 1, (name, result.output)
        assert "Traceback" not in result.output
        answers[name] = result.stderr
    first = answers["analyze"]
    assert first.startswith(f"error: {log}: is damaged (SQLite: ") and "\nhint: Restore it from a backup" in first
    assert len(first.splitlines()) == 2  # one error line and one hint, whatever SQLite listed
    assert answers == {name: first for name in answers}  # the same words from every command
    assert log.read_bytes() == before
    assert list(out.iterdir()) == []  # no figure, no CSV
