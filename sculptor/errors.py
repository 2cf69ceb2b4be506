"""The one kind of error a user can cause, and the exit codes it maps to.

Every library error that a user can fix (a board that is missing, a log
file that is not a log, a scenario with an unknown key, Graphviz not
installed ...) is a :class:`UserError`: it carries a message naming the
place, a hint naming the fix, and the exit code. Library code raises it and
never prints or exits; the CLI turns it into ``error:`` / ``hint:`` lines on
stderr and the exit code in one place (``sculptor.cli``). It sits below
every package, so anything can raise it.

The exit codes (README.md, docs/runtime.md "Exit codes"):

====  =====================================================================
 0    done
 1    the user's input or environment is wrong: a file's contents, a missing
      board or program, a log file that cannot be used, an output that
      cannot be written
 2    the command line itself is wrong: click's usage errors, an unknown
      option value (``--links nosuch``, ``--scenario nosuch``), options
      that contradict each other
====  =====================================================================
"""

from __future__ import annotations

#: Exit code: the user's input or environment is wrong.
INPUT = 1
#: Exit code: the command line itself is wrong (click's own usage errors exit with it too).
USAGE = 2


class UserError(Exception):
    """A problem the user can fix.

    Parameters
    ----------
    message : str
        What is wrong, naming the file, board or option concerned. Empty when
        the details were reported already (compiler diagnostics, ``fmt --check``).
    hint : str
        What to do about it (may be empty).
    exit_code : int
        :data:`INPUT` unless given; a subclass may set its own default.
    """

    exit_code: int = INPUT

    def __init__(self, message: str = "", hint: str = "", exit_code: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint
        if exit_code is not None:
            self.exit_code = exit_code


class UsageError(UserError):
    """The command line names something that does not exist or asks for contradicting things (exit 2)."""

    exit_code = USAGE
