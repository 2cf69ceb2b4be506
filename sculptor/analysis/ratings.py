"""Sample points from a CSV of ratings (the user study's questionnaire cards)."""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path

from sculptor.errors import UserError

#: Visitor columns a ratings file may have: none, the floor plane, or the floor plane and the height.
_AXES = ((), ("x", "y"), ("x", "y", "z"))
#: Field separators a ratings file may use: spreadsheets write commas, or semicolons where the comma is
#: the decimal mark, or tabs.
_DELIMITERS = (",", ";", "\t")


class RatingsError(UserError, ValueError):
    """A ratings file the analysis cannot use; the message names the line and the fix."""


@dataclass
class Sample:
    """One sample point: a time, optionally a rating and where the visitor stood.

    ``origin`` (``file:line``) lets a message about the sample point at its source.
    """

    time: float
    rating: float | None = None
    visitor: tuple[float, ...] | None = None
    origin: str | None = None


def read_ratings(path: str | os.PathLike) -> list[Sample]:
    """Read ``time,rating[,x,y[,z]]`` rows (a header line naming the columns is required).

    Takes what spreadsheets write: UTF-8 with or without a byte-order mark,
    any line ends, header names in any case, and commas, semicolons or tabs
    between the fields (the header's separator is the file's).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise RatingsError(f"{path}: cannot read the ratings file ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        before = path.read_bytes()[:exc.start].replace(b"\r\n", b"\n").replace(b"\r", b"\n")
        line = before.count(b"\n") + 1
        raise RatingsError(f"{path}:{line}: the ratings file is not UTF-8 text; "
                           "save it as CSV UTF-8 (in a spreadsheet: CSV UTF-8, comma delimited)") from None
    lines = text.splitlines()
    header = lines[0] if lines else ""
    delimiter = max(_DELIMITERS, key=header.count)
    reader = csv.reader(lines, delimiter=delimiter)
    columns = [c.strip().lower() for c in next(reader, [])]
    if "time" not in columns or "rating" not in columns:
        raise RatingsError(f"{path}:1: the header must name the columns 'time' and 'rating' "
                           f"(and optionally x, y, z for where the visitor stood); found {columns or 'nothing'}")
    axes = tuple(a for a in ("x", "y", "z") if a in columns)
    if axes not in _AXES:
        raise RatingsError(f"{path}:1: the visitor columns must be x,y or x,y,z; found {', '.join(axes)}")
    samples = []
    for cells in reader:
        if not cells:
            continue  # a blank line
        where = f"{path}:{reader.line_num}"
        if len(cells) != len(columns):
            raise RatingsError(f"{where}: {len(cells)} fields but the header names {len(columns)} "
                               f"({', '.join(columns)}); make the row match the header")
        row = dict(zip(columns, (c.strip() for c in cells)))
        try:
            visitor = tuple(float(row[a]) for a in axes) if axes else None
            samples.append(Sample(float(row["time"]), float(row["rating"]), visitor, where))
        except ValueError:
            got = [row[c] for c in ["time", "rating", *axes]]
            decimal = "; write decimals with a point (2.5, not 2,5)" if any("," in v for v in got) else ""
            raise RatingsError(f"{where}: expected numbers in time, rating{''.join(', ' + a for a in axes)}; "
                               f"got {', '.join(got)}{decimal}") from None
    if not samples:
        raise RatingsError(f"{path}: no rating rows after the header")
    return samples
