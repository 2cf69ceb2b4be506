"""Tick rows as CSV, one row per node tick, streamed so any log size fits in memory."""

from __future__ import annotations

import csv
import os
from collections.abc import Iterable
from itertools import chain
from typing import TextIO

from sculptor.record.reader import LogReader
from sculptor.record.vectors import as_json

#: Columns of the export, in order (docs/data.md describes each).
COLUMNS = (
    "session", "time", "node", "cluster", "engine", "output", "prediction_error", "action_value", "region",
    "regions", "epsilon", "explored", "m_max", "idle", "best_action", "relative_action_value", "sensors", "prediction",
)

_SQL = """SELECT t.session, t.time, n.name, n.cluster, t.engine, t.output, t.error, t.action_value, t.region,
                 t.regions, t.epsilon, t.explored, t.m_max, t.idle, t.best_action, t.relative_action_value,
                 t.sensors, t.prediction
          FROM ticks t JOIN nodes n ON n.id = t.node {where} ORDER BY t.session, t.time"""


def export_csv(path: str | os.PathLike, out: TextIO | str | os.PathLike, *, session: int | None = None) -> int:
    """Write the tick rows of ``session`` (all sessions when None) to ``out``; return the row count.

    ``out`` is a text stream or a file path. A path is opened only once the
    log, the session and the first rows have been read, so a refused log
    leaves no empty CSV behind; a regular file is removed again if the
    export fails part way, so no truncated CSV passes for a whole one.
    """
    with LogReader(path) as log:  # checked whole: analyze, plot and export refuse the same damaged logs
        params: tuple = ()
        where = ""
        if session is not None:
            where, params = "WHERE t.session = ?", (log.session(session).id,)
        chunks = log.rows(_SQL.format(where=where), params)
        first = next(chunks, [])
        if not isinstance(out, (str, os.PathLike)):
            return _write(out, chain([first], chunks))
        with open(out, "w", newline="", encoding="utf-8") as fh:
            try:
                return _write(fh, chain([first], chunks))
            except BaseException:
                if os.path.isfile(out):
                    os.unlink(out)
                raise


def _write(out: TextIO, chunks: Iterable[list[tuple]]) -> int:
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(COLUMNS)
    count = 0
    for rows in chunks:
        writer.writerows(map(_cells, rows))
        count += len(rows)
    return count


def _cells(row: tuple) -> list:
    """A row's CSV cells: NULL as empty, the two vectors (the last columns) as JSON lists in any schema."""
    return ["" if v is None else v for v in (*row[:-2], as_json(row[-2]), as_json(row[-1]))]
