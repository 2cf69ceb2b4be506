"""Ctrl-C during a run: the run stops between two tasks, never inside one.

Python raises KeyboardInterrupt wherever the main thread is when SIGINT
arrives. Inside a rate group's tick that was between two nodes: the first
had ticked and were counted, but the group's block never reached the sink,
so the summary reported up to a group's worth of node ticks more than the
log held (issue 18, defect 11: 835 against 828); inside the recorder it
could drop a batch it had already taken, or cut a frame to the writer in
half. While a run is on, SIGINT instead asks the scheduler to stop after the
task now running, so every tick counted is a tick the sink has.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass
class Interrupts:
    """What the run has been asked: ``requested`` a stop; ``closing`` is set by the run once it is closing."""

    requested: bool = False
    closing: bool = False


@contextmanager
def stop_between_tasks(stop: Callable[[], None]) -> Iterator[Interrupts]:
    """While inside, SIGINT calls ``stop`` (``Runtime.stop``: return after the task now running)
    instead of raising KeyboardInterrupt inside that task.

    A second SIGINT while that task still runs raises KeyboardInterrupt (a
    task that does not end can still be left); one that comes while the run
    is ``closing`` is ignored, so the log gets finished. A SIGINT the process
    ignores (a background job) stays ignored, while a signal another handler
    forwards here (SIGTERM, SIGHUP: sculptor.cli.stopping) still stops the
    run. Off the main thread, where Python runs no signal handler, or when
    SIGINT's handler is not Python's, nothing changes.
    """
    state = Interrupts()
    previous = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or previous is None:
        yield state
        return

    def on_interrupt(signum: int, frame: object) -> None:
        if state.closing or (signum == signal.SIGINT and previous == signal.SIG_IGN):
            return
        if state.requested:
            raise KeyboardInterrupt
        state.requested = True
        stop()

    signal.signal(signal.SIGINT, on_interrupt)
    try:
        yield state
    finally:
        signal.signal(signal.SIGINT, previous)
