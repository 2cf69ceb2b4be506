"""SIGTERM and SIGHUP stop a run the way Ctrl-C does: outputs set safe, engines saved, the session ended.

``systemctl stop``, ``kill PID`` and most process supervisors send SIGTERM;
a terminal that is closed (or an ssh connection that drops) sends SIGHUP.
Python's default for both ends the process at once: the boards were left
to their own host timeout, the engines' learning since their last periodic
snapshot was lost, the session stayed open in the log and the rows in
flight were lost. The exit status is the shell's 128 + the signal's number
(130 for Ctrl-C, 143 for SIGTERM, 129 for SIGHUP).

Both are handed to whatever handles SIGINT at that moment: during a run,
the runtime's handler, which stops the run between two tasks
(sculptor.runtime.interrupts); otherwise Python's, which raises
KeyboardInterrupt.
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import click


#: The signals turned into Ctrl-C while a run is on.
SIGNALS = (signal.SIGTERM, signal.SIGHUP)


@dataclass
class Stop:
    """The signal that stopped an interrupted run: Ctrl-C's SIGINT unless one of :data:`SIGNALS` came."""

    signum: int = signal.SIGINT

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    def end(self, interrupted: bool) -> None:
        """After the summary: exit as the shell expects of a process the signal stopped, if it did."""
        if interrupted:
            raise click.exceptions.Exit(self.exit_code)


@contextmanager
def stopped_like_ctrl_c() -> Iterator[Stop]:
    """While inside, SIGTERM and SIGHUP do what Ctrl-C does (once: another must not break the clean stop)."""
    stop = Stop()

    def on_signal(signum: int, frame: object) -> None:
        if stop.signum in SIGNALS:
            return
        stop.signum = signum
        ctrl_c = signal.getsignal(signal.SIGINT)
        if not callable(ctrl_c):  # SIGINT ignored or left to the system: a stop is still a stop
            raise KeyboardInterrupt
        ctrl_c(signum, frame)

    previous = {signum: signal.signal(signum, on_signal) for signum in SIGNALS}
    try:
        yield stop
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
