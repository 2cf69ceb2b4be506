"""The one table of units, read by the language, the command line and scenario files.

A unit has one canonical symbol, a dimension, the factor that turns a value
in it into the dimension's base unit (seconds, hertz, a plain fraction) and
the other spellings it is accepted as. ``words`` are spellings that are *not*
accepted but are common enough to deserve a "did you mean" (``5 sec`` ->
``5 s``). A hint only ever names units of the dimension asked for, so a
misspelt time is never offered a frequency.

Nothing here imports the rest of sculptor: the compiler, the CLI and the
simulator all sit above it.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

Dimension = str  # "time" | "frequency" | "fraction"


@dataclass(frozen=True)
class Unit:
    """One unit: its symbol, dimension, factor to the base unit, and accepted aliases."""

    symbol: str
    dimension: Dimension
    factor: float
    aliases: tuple[str, ...] = ()
    words: tuple[str, ...] = ()

    @property
    def spellings(self) -> tuple[str, ...]:
        return (self.symbol, *self.aliases)


UNITS: tuple[Unit, ...] = (
    Unit("ms", "time", 0.001, words=("millisecond", "milliseconds", "msec", "msecs", "millis")),
    Unit("s", "time", 1.0, words=("sec", "secs", "second", "seconds")),
    Unit("min", "time", 60.0, aliases=("m",), words=("mins", "minute", "minutes")),
    Unit("h", "time", 3600.0, words=("hr", "hrs", "hour", "hours")),
    Unit("Hz", "frequency", 1.0, words=("hz", "hertz")),
    Unit("%", "fraction", 0.01, words=("percent", "pct")),
)

_BY_SPELLING: dict[str, Unit] = {s: u for u in UNITS for s in u.spellings}

#: what each dimension is called in messages ("a unit of time")
DIMENSION_NOUNS = {"time": "time", "frequency": "frequency", "fraction": "fractions"}
#: the base unit of each dimension, which `factor` converts to
BASE = {"time": "s", "frequency": "Hz", "fraction": ""}


class UnitError(ValueError):
    """Text that is not a duration; `advice` says what to write, `word` is the wrong unit (if that was it)."""

    def __init__(self, text: str, advice: str, word: str | None = None):
        super().__init__(f"{text!r} is not a duration: {advice}")
        self.text, self.advice, self.word = text, advice, word


def lookup(spelling: str | None) -> Unit | None:
    """The unit spelt `spelling` (symbol or alias, case-sensitive), or None."""
    return _BY_SPELLING.get(spelling) if spelling is not None else None


def of(dimension: Dimension) -> tuple[Unit, ...]:
    """The units of one dimension, in table order."""
    return tuple(u for u in UNITS if u.dimension == dimension)


def symbols(*dimensions: Dimension) -> str:
    """'ms, s, min, h' for messages (every unit when no dimension is given)."""
    return ", ".join(u.symbol for u in UNITS if not dimensions or u.dimension in dimensions)


def closest(word: str, dimensions: tuple[Dimension, ...] = ()) -> Unit | None:
    """The unit `word` most likely misspells, among `dimensions` (every unit when empty)."""
    units = [u for u in UNITS if not dimensions or u.dimension in dimensions]
    names: dict[str, Unit] = {}
    for u in units:
        for name in (*u.spellings, *u.words):
            names.setdefault(name.lower(), u)
    low = word.lower()
    if low in names:
        return names[low]
    close = difflib.get_close_matches(low, list(names), n=1, cutoff=0.6)
    return names[close[0]] if close else None


def unit_advice(number: str, word: str, dimensions: tuple[Dimension, ...]) -> str:
    """Why `word` is not a unit of `dimensions`, and the closest one that is."""
    accepted = symbols(*dimensions)
    known = lookup(word)
    nouns = " or ".join(DIMENSION_NOUNS[d] for d in dimensions)
    if known is not None:
        return f"'{word}' is a unit of {DIMENSION_NOUNS[known.dimension]}, not of {nouns}; use {accepted}"
    guess = closest(word, dimensions)
    advice = f"; did you mean {number} {guess.symbol}?" if guess else ""
    return f"'{word}' is not a unit of {nouns} ({accepted}){advice}"


# ----------------------------------------------------------- durations

_NUMBER = r"(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_PART = re.compile(rf"\s*({_NUMBER})\s*([A-Za-z%]+)?\s*")
DURATION_EXAMPLES = "30, 30s, 500ms, 7.5min, 2m or 1h30m"


def parse_duration(text: str) -> float:
    """Seconds in `text`: a number (seconds) or number-unit parts, ``500ms``, ``7.5min``, ``1h30m``.

    Raises
    ------
    UnitError
        When `text` is not a duration in the time units of :data:`UNITS`.
    """
    pos, total, parts = 0, 0.0, 0
    while pos < len(text):
        m = _PART.match(text, pos)
        if m is None or m.end() == pos:
            break
        unit = lookup(m.group(2)) if m.group(2) else _BY_SPELLING["s"]
        if unit is None or unit.dimension != "time":
            raise UnitError(text, unit_advice(m.group(1), m.group(2), ("time",)), m.group(2))
        total += float(m.group(1)) * unit.factor
        parts, pos = parts + 1, m.end()
    if parts == 0 or pos != len(text):
        raise UnitError(text, f"write e.g. {DURATION_EXAMPLES}")
    return total



def markdown_table() -> str:
    """The unit table of docs/language.md (written there by sculptor/doctables.py)."""
    rows = ["| unit | dimension | equals | also written |", "|---|---|---|---|"]
    for u in UNITS:
        also = ", ".join(f"`{a}`" for a in u.aliases)
        rows.append(f"| `{u.symbol}` | {u.dimension} | {u.factor:g}{(' ' + BASE[u.dimension]) if BASE[u.dimension] else ''} | {also} |")
    return "\n".join(rows) + "\n"
