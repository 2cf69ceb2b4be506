"""The `sculptor` command: a click group whose commands live one module per area.

Each area module (lang, run, record, hardware) defines its commands and
registers them on :data:`main` by importing it from here; commands stay thin
and call library functions that return data.
"""

from __future__ import annotations

import importlib

import click

from sculptor import __version__


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="sculptor")
def main() -> None:
    """Declare, learn and run interactive living sculptures."""


# Area modules register their commands on `main` when imported.
for _area in ("lang", "simulate", "record", "hardware"):
    try:
        importlib.import_module(f"sculptor.cli.{_area}")
    except ModuleNotFoundError as exc:  # an area not built yet
        if exc.name != f"sculptor.cli.{_area}":
            raise
