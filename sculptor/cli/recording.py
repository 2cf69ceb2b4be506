"""The recording options of `simulate` and `run` (--log, --no-log, --resume) and the one way both open their log."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import click

from sculptor.cli.console import err
from sculptor.graph import Graph

_OPTIONS = (
    click.option("--log", "log", type=click.Path(dir_okay=False, path_type=Path),
                 help="Record the run into this SQLite file (default: a new file in the user data folder)."),
    click.option("--no-log", is_flag=True, help="Do not record the run."),
    click.option("--resume", "resume", type=click.Path(exists=True, dir_okay=False, path_type=Path),
                 help="Continue learning from the newest engine snapshots in this log (a new session in it)."),
)


def log_options(command: Callable) -> Callable:
    """Add --log, --no-log and --resume (parameters ``log``, ``no_log``, ``resume``)."""
    for option in reversed(_OPTIONS):
        command = option(command)
    return command


def check_log_options(log: Path | None, no_log: bool, resume: Path | None) -> None:
    """Refuse contradicting recording options before any work is done."""
    if resume is not None and log is not None:
        raise click.UsageError("--resume records a new session into the log it resumes from, so --log has no "
                               "effect; drop --log (or drop --resume to start afresh in the --log file)")
    if resume is not None and no_log:
        raise click.UsageError("--resume records a new session into the log it resumes from; drop --no-log "
                               "(or drop --resume to run unrecorded with new engines)")
    if log is not None and no_log:
        raise click.UsageError("--no-log and --log contradict each other; drop one of them")


def open_log(file: Path, graph: Graph, *, seed: int, backend: str, scenario: str | None = None,
             log: Path | None, no_log: bool, resume: Path | None) -> tuple[Any, dict | None]:
    """The run's recorder and the engines --resume restored ((None, None) with --no-log).

    Raises
    ------
    LogFileError
        For a log that cannot be used (exit 1), before anything is written to it.
    """
    if no_log:
        return None, None
    from sculptor.runtime.recording import open_recording  # numpy and the recorder only for a recorded run

    say_if_slow_to_check(resume or log, "before appending to it")
    rec = open_recording(file, graph, seed=seed, backend=backend, scenario=scenario, log=log, resume=resume)
    if rec.fresh:
        err.print(f"note: {resume} holds no engine snapshot of {', '.join(rec.fresh)}; "
                  "these nodes start with new engines", markup=False)
    if rec.stray:
        err.print(f"warning: {resume} holds engines of nodes this sculpture lacks: {', '.join(rec.stray)}",
                  markup=False)
    return rec.recorder, rec.learners


#: Logs this large take a noticeable time to check before they are read or appended to (~2 s per GB, cached).
_SLOW_CHECK_BYTES = 256 * 2**20


def say_if_slow_to_check(path: str | Path | None, doing: str) -> None:
    """Say why a command waits: the whole log is checked (``PRAGMA quick_check``) before it is used."""
    try:
        size = Path(path).stat().st_size if path is not None else 0
    except OSError:
        return  # a missing or unreadable log is reported by the recorder or the reader
    if size >= _SLOW_CHECK_BYTES:
        err.print(f"checking {path} ({size / 1e9:.1f} GB) {doing} ...", markup=False)
