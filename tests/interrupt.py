"""Child processes that a test's SIGINT reaches, however the test suite itself was started."""

from __future__ import annotations

import signal


def default_sigint() -> None:
    """``preexec_fn`` of a child a test interrupts: a shell starts background jobs with SIGINT
    ignored, the child inherits that, and its Python then never turns SIGINT into KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
