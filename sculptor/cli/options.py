"""Options shared by several commands (compile, graph, simulate, run), so they
are spelt and documented the same everywhere."""

from __future__ import annotations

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
seed_option = click.option(
    "--seed", "seed", type=int, default=0, show_default=True, help="Seed of every random generator in the run.",
)


def format_option(*choices: str, default: str | None = None) -> Callable:
    """`--format` with the given choices (the first is the default unless `default` is given)."""
    return click.option(
        "--format", "fmt", type=click.Choice(choices), default=default or choices[0], show_default=True,
        help="Output format.",
    )
