"""Real logs, damaged for real: a recorded `sculptor simulate` run whose pages or length a test then ruins.

No mocks: the log is written by the real recorder and writer process, the
damage is bytes overwritten in (or cut off) the SQLite file, and the
commands under test open it with the real SQLite.
"""

from __future__ import annotations

import shutil
import sqlite3
from pathlib import Path

from click.testing import CliRunner

from sculptor.cli import main

ROOT = Path(__file__).resolve().parents[1]
SINGLE_LIGHT = ROOT / "examples" / "single_light.sculpt"
PAGE = 4096
#: What overwritten pages hold: not a b-tree page SQLite can parse (as a disk's or copy's garbage would be).
GARBAGE = bytes([0xA5]) * PAGE


def invoke(*args: object):
    """``sculptor ARGS`` in this process (click's CliRunner), as the user would type it."""
    return CliRunner().invoke(main, [str(a) for a in args])


def recorded_run(path: Path, duration: str = "300s") -> Path:
    """A real log at ``path``: `sculptor simulate` of the single light (one CBLA node) for ``duration``,
    ended cleanly, so it holds ticks, tick blocks and the node's engine snapshot."""
    result = invoke("simulate", SINGLE_LIGHT, "--duration", duration, "--log", path)
    assert result.exit_code == 0, result.output
    return path


def copy_of(log: Path, path: Path) -> Path:
    shutil.copyfile(log, path)
    return path


def leaf_pages(path: Path, tables: tuple[str, ...]) -> list[int]:
    """The numbers of the leaf pages of ``tables``, each table's in its rows' order (SQLite's dbstat)."""
    with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
        marks = ",".join("?" * len(tables))
        rows = db.execute(f"SELECT pageno FROM dbstat WHERE name IN ({marks}) AND pagetype = 'leaf' "
                          "ORDER BY name, path", tables).fetchall()
    db.close()
    return [p for (p,) in rows]


def overwrite_pages(path: Path, pages: list[int]) -> None:
    """Overwrite whole pages (numbered from 1, as SQLite does) with :data:`GARBAGE`."""
    data = bytearray(path.read_bytes())
    for page in pages:
        data[(page - 1) * PAGE : page * PAGE] = GARBAGE
    path.write_bytes(bytes(data))


def damage_late_tick_pages(path: Path) -> Path:
    """Garbage over the second half of the leaf pages of ``ticks`` and ``tick_blocks``: every reader that
    goes through the tick data meets it, while the first ticks, the nodes and the snapshots stay readable."""
    for table in ("ticks", "tick_blocks"):
        pages = leaf_pages(path, (table,))
        overwrite_pages(path, pages[len(pages) // 2:])
    return path


def truncate(path: Path) -> Path:
    """Cut the file to half its length at a page boundary (a copy that stopped part way)."""
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2 // PAGE * PAGE])
    return path
