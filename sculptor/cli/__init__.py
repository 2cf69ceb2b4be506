"""The `sculptor` command: a click group whose commands live one module per area.

Each area module (lang, simulate, record, hardware) defines its commands on
:data:`main` with ``@main.command()``. The group imports an area module only
when one of its commands runs, so `sculptor validate` never pays for numpy,
scikit-learn or matplotlib.

The group is also the one failure path: a command (or the library under it)
raises a :class:`~sculptor.errors.UserError`, and :meth:`_AreaGroup.invoke`
prints it as ``error:`` / ``hint:`` lines on stderr and exits with its code
(0 ok, 1 the input or environment is wrong, 2 the command line is wrong;
click's own usage errors exit 2 as click prints them).
"""

from __future__ import annotations

import importlib
import os
import sys

import click

from sculptor.cli.console import err
from sculptor.errors import UserError

#: command name -> the area module that defines it
COMMANDS = {
    "validate": "lang", "compile": "lang", "graph": "lang", "fmt": "lang",
    "simulate": "simulate",
    "analyze": "record", "plot": "record", "export": "record",
    "devices": "hardware", "run": "hardware", "poke": "hardware", "sample": "hardware", "layout": "hardware",
}


def show(exc: UserError) -> None:
    """``error:`` for each line of the message (none when it was reported already), then ``hint:``."""
    for line in exc.message.splitlines():
        err.print(f"error: {line}")
    if exc.hint:
        err.print(f"hint: {exc.hint}")


class _AreaGroup(click.Group):
    """A group that imports a command's area module on first use, and renders every UserError."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(COMMANDS) | set(self.commands))

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name not in self.commands and name in COMMANDS:
            importlib.import_module(f"sculptor.cli.{COMMANDS[name]}")
        return self.commands.get(name)

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except UserError as exc:
            show(exc)
            ctx.exit(exc.exit_code)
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
