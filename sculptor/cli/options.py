"""Options shared by several commands (compile, graph, simulate, run), so they
are spelt and documented the same everywhere."""

from __future__ import annotations

import re
from typing import Callable

import click

links_option = click.option(
    "--links", "links", metavar="NAME", default=None,
    help="Link set to use (default: the sculpture's default_links, else the first declared).",
)
profile_option = click.option(
    "--profile", "profile", metavar="NAME", default=None,
    help="Parameter profile to apply (default: the sculpture's default_profile, else none).",
)
seed_option = click.option(  # at most 2**63 - 1: a log stores the seed as an SQLite INTEGER
    "--seed", "seed", type=click.IntRange(0, 2**63 - 1), default=0, show_default=True,
    help="Seed of every random generator in the run.",
)


def format_option(*choices: str, default: str | None = None) -> Callable:
    """`--format` with the given choices (the first is the default unless `default` is given)."""
    return click.option(
        "--format", "fmt", type=click.Choice(choices), default=default or choices[0], show_default=True,
        help="Output format.",
    )


_UNITS = {"ms": 0.001, "s": 1.0, "m": 60.0, "min": 60.0, "h": 3600.0}
_PART = re.compile(r"(\d+(?:\.\d*)?|\.\d+)\s*(ms|min|s|m|h)?")


class Duration(click.ParamType):
    """Seconds written as ``30``, ``30s``, ``500ms``, ``2m``, ``1h30m``, ``7m30s``."""

    name = "duration"

    def convert(self, value, param, ctx):
        if isinstance(value, (int, float)):
            return float(value)
        text = value.strip().lower()
        parts = list(_PART.finditer(text))
        if not text or "".join(p.group(0) for p in parts).replace(" ", "") != text.replace(" ", ""):
            self.fail(f"{value!r} is not a duration; write e.g. 30, 30s, 500ms, 2m or 1h30m", param, ctx)
        return sum(float(p.group(1)) * _UNITS[p.group(2) or "s"] for p in parts)


DURATION = Duration()
