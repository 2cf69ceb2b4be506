"""Sample points from a CSV of ratings (the user study's questionnaire cards)."""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path


class RatingsError(ValueError):
    """A ratings file the analysis cannot use; the message names the line and the fix."""


@dataclass
class Sample:
    """One sample point: a time, optionally a rating and where the visitor stood."""

    time: float
    rating: float | None = None
    visitor: tuple[float, ...] | None = None


def read_ratings(path: str | os.PathLike) -> list[Sample]:
    """Read ``time,rating[,x,y[,z]]`` rows (a header line naming the columns is required)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise RatingsError(f"{path}: cannot read the ratings file ({exc.strerror})") from None
    reader = csv.DictReader(text.splitlines())
    columns = [c.strip() for c in reader.fieldnames or []]
    if "time" not in columns or "rating" not in columns:
        raise RatingsError(f"{path}:1: the header must name the columns 'time' and 'rating' "
                           f"(and optionally x, y, z for where the visitor stood); found {columns or 'nothing'}")
    axes = [a for a in ("x", "y", "z") if a in columns]
    samples = []
    for line, row in enumerate(reader, start=2):
        row = {k.strip(): (v or "").strip() for k, v in row.items() if k}
        try:
            visitor = tuple(float(row[a]) for a in axes) if axes else None
            samples.append(Sample(float(row["time"]), float(row["rating"]), visitor))
        except ValueError:
            raise RatingsError(f"{path}:{line}: expected numbers in time, rating{''.join(', ' + a for a in axes)}; "
                               f"got {', '.join(row.get(c, '') for c in ['time', 'rating', *axes])}") from None
    if not samples:
        raise RatingsError(f"{path}: no rating rows after the header")
    return samples
