"""How commands fail: each failure becomes a :class:`~sculptor.errors.UserError` raised to the group.

The group (:mod:`sculptor.cli`) is the one place that prints it and sets the
exit code; the helpers here are the failures several commands share: a file
that does not compile, a graph the runtime refuses, an output that cannot be
written.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from sculptor.cli.console import report
from sculptor.errors import INPUT, USAGE, UserError

if TYPE_CHECKING:
    from sculptor.lang.compiler import CompileResult
    from sculptor.lang.diagnostics import Diagnostic


def compile_failure(diagnostics: Iterable[Diagnostic]) -> UserError:
    """The error ending a command whose file did not compile (its diagnostics are reported already).

    Exit 2 when an option of the command line names nothing in the file
    (``--links nosuch``), else 1.
    """
    usage = any(d.is_error and d.option for d in diagnostics)
    return UserError(exit_code=USAGE if usage else INPUT)


def compiled(file: str | Path, links: str | None = None, profile: str | None = None) -> CompileResult:
    """``file`` compiled, its diagnostics reported on stderr; a :func:`compile_failure` if it has errors."""
    from sculptor.lang import compile_file  # the compiler loads only for commands that compile

    result = compile_file(str(file), links=links, profile=profile)
    report(result.diagnostics, result.sources)
    if result.graph is None:
        raise compile_failure(result.diagnostics)
    return result


@contextmanager
def refused_run(file: str | Path) -> Iterator[None]:
    """A run of ``file``, whose refusal by the runtime or stop by the recorder is the user's to fix (exit 1).

    The runtime refuses a graph it cannot run with a ValueError (a saved engine
    that does not fit the node, a parameter the compiler let through); a
    recorder that fails (disk full) raises a RuntimeError.
    """
    try:
        yield
    except UserError:
        raise
    except ValueError as exc:
        raise UserError(f"{file}: the runtime refused it: {exc}") from exc
    except RuntimeError as exc:
        raise UserError(f"the run stopped: {exc}") from exc


def cannot_write(path: str | Path, exc: OSError) -> UserError:
    """An output file that cannot be written: a folder or permission problem is the user's (exit 1)."""
    return UserError(f"cannot write {path}: {exc.strerror or exc}",
                     "check that its folder exists and that you may write there")


def write_output(path: str | Path, data: bytes) -> None:
    """Write a command's output file (:func:`cannot_write` if that fails)."""
    try:
        Path(path).write_bytes(data)
    except OSError as exc:
        raise cannot_write(path, exc) from None
