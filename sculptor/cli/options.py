"""Options shared by several commands (compile, graph, simulate, run), so they
are spelt and documented the same everywhere."""

from __future__ import annotations

from typing import Callable

import click

from sculptor import units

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


class Duration(click.ParamType):
    """Seconds written with the time units of :mod:`sculptor.units`: ``30``, ``30s``, ``500ms``, ``2m``, ``1h30m``."""

    name = "duration"

    def convert(self, value, param, ctx):
        if isinstance(value, (int, float)):
            return float(value)
        try:
            return units.parse_duration(value)
        except units.UnitError as exc:
            self.fail(str(exc), param, ctx)


DURATION = Duration()

