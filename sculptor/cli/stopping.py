"""SIGTERM stops a run the way Ctrl-C does: outputs set safe, engines saved, the log's session ended.

``systemctl stop``, ``kill PID`` and most process supervisors send SIGTERM,
and Python's default for it ends the process at once: the boards were left
to their own host timeout, the session stayed open in the log and the rows
in flight were lost. The exit status is the shell's 128 + the signal's
number (130 for Ctrl-C, 143 for SIGTERM).
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass
class Stop:
    """The signal that stopped an interrupted run: Ctrl-C's SIGINT unless a SIGTERM came."""

    signum: int = signal.SIGINT

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


@contextmanager
def stopped_like_ctrl_c() -> Iterator[Stop]:
    """While inside, SIGTERM raises KeyboardInterrupt (once: a second one must not break the clean stop)."""
    stop = Stop()

    def on_sigterm(signum: int, frame: object) -> None:
        if stop.signum == signal.SIGTERM:
            return
        stop.signum = signum
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        yield stop
    finally:
        signal.signal(signal.SIGTERM, previous)
