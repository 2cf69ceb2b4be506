"""The `sculptor` command: a click group whose commands live one module per area.

Each area module (lang, simulate, record, hardware) defines its commands on
:data:`main` with ``@main.command()``. The group imports an area module only
when one of its commands runs, so `sculptor validate` never pays for numpy,
scikit-learn or matplotlib.
"""

from __future__ import annotations

import importlib
import os
import sys

import click

#: command name -> the area module that defines it
COMMANDS = {
    "validate": "lang", "compile": "lang", "graph": "lang", "fmt": "lang",
    "simulate": "simulate",
    "analyze": "record", "plot": "record", "export": "record",
    "devices": "hardware", "run": "hardware", "poke": "hardware", "sample": "hardware", "layout": "hardware",
}


class _AreaGroup(click.Group):
    """A group that imports a command's area module on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(COMMANDS) | set(self.commands))

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name not in self.commands and name in COMMANDS:
            importlib.import_module(f"sculptor.cli.{COMMANDS[name]}")
        return self.commands.get(name)

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except BrokenPipeError:
            # `sculptor export log | head`: the reader has gone. Stop quietly, as
            # cat does (status 128 + SIGPIPE), and keep Python's exit-time flush
            # of stdout from complaining again.
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            ctx.exit(141)


@click.group(cls=_AreaGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sculptor", prog_name="sculptor")
def main() -> None:
    """Declare, learn and run interactive living sculptures."""
