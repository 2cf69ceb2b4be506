"""Ctrl-C stops a run between two tasks: the summary counts exactly the node ticks its sink was given.

Real SIGINTs to this process, sent by a timer thread once the run is going
(Python runs the handler on the main thread, inside the run).
"""

from __future__ import annotations

import os
import random
import signal
import threading
import time
from pathlib import Path

import pytest

from sculptor.backends.sim import SimBackend
from sculptor.lang import compile_file
from sculptor.runtime import ListSink, simulate

TESTBED = Path(__file__).resolve().parents[2] / "examples" / "testbed.sculpt"


@pytest.fixture(scope="module")
def testbed():
    return compile_file(TESTBED).graph


def _interrupt_after(delays: list[float]):
    """A progress callback that, at the run's first progress report, arms SIGINTs ``delays`` seconds later."""
    timers: list[threading.Timer] = []

    def progress(_):
        if not timers:
            for delay in delays:
                timers.append(threading.Timer(delay, os.kill, (os.getpid(), signal.SIGINT)))
                timers[-1].start()

    return progress, timers


def _rows(sink: ListSink) -> int:
    return sum(len(block.layout.nodes) for block in sink.blocks)


@pytest.mark.parametrize("seed", range(12))
def test_ctrl_c_at_any_moment_leaves_the_summary_equal_to_what_the_sink_holds(testbed, seed):
    """The test bed's rate groups tick 12 to 24 nodes at once: a KeyboardInterrupt raised between two of
    them counted ticks whose block never reached the sink (issue 18, defect 11)."""
    delay = random.Random(seed).uniform(0.05, 0.6)
    sink = ListSink()
    progress, timers = _interrupt_after([delay])
    summary = simulate(testbed, SimBackend(), duration=1e6, seed=seed, sink=sink, progress=progress, chunk=1.0)
    timers[0].join()
    assert summary.interrupted and sink.closed
    assert summary.node_ticks == _rows(sink) > 0, f"SIGINT {delay:.3f} s into the run"
    assert summary.node_ticks == len(sink.records)


class _StuckSink(ListSink):
    """A sink whose ``ticks`` hangs once ``stuck`` is set (a writer that stopped reading, say)."""

    stuck = False

    def ticks(self, block) -> None:
        super().ticks(block)
        if self.stuck:
            time.sleep(30)


def test_a_second_ctrl_c_leaves_a_task_that_does_not_end(testbed):
    sink = _StuckSink()
    arm, timers = _interrupt_after([0.3, 0.6])

    def progress(report):
        # the sink hangs from the run's first progress report on, before either SIGINT (a timer from
        # the test's start raced a slow start of the run, whose first block then hung before any SIGINT)
        arm(report)
        sink.stuck = True

    started = time.perf_counter()
    summary = simulate(testbed, SimBackend(), duration=1e6, seed=1, sink=sink, progress=progress, chunk=1.0)
    assert summary.interrupted and sink.closed
    assert time.perf_counter() - started < 10


class _InterruptedWhileClosing(ListSink):
    """A sink that gets a Ctrl-C while it closes, and takes a while to finish."""

    def close(self) -> None:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.2)  # the handler runs on the main thread, here
        super().close()


def test_ctrl_c_while_the_run_closes_does_not_stop_the_closing(testbed):
    sink = _InterruptedWhileClosing()
    progress, timers = _interrupt_after([0.2])
    summary = simulate(testbed, SimBackend(), duration=1e6, seed=2, sink=sink, progress=progress, chunk=1.0)
    assert summary.interrupted and sink.closed
    assert summary.node_ticks == _rows(sink)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the run gave SIGINT back
