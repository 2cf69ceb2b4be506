"""A single-threaded, event-ordered, multi-rate tick scheduler.

A heap holds the next deadline of every periodic task. Deadlines are
``phase + k * period`` in integer nanoseconds (never accumulated), so every
task keeps its own rate exactly over any run length. Tasks due at the same
instant run by priority, then in the order they were added: deterministic.

On a wall clock a task that wakes up more than one period late has missed
deadlines; it skips to its next deadline on the original grid (no catch-up
burst, no drift) and the misses are reported as overruns.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from dataclasses import dataclass, field

from sculptor.runtime.clock import NS, Clock, to_ns


@dataclass
class Task:
    """One periodic job: ``action(t)`` is called at t = phase + k * period."""

    name: str
    period_ns: int
    phase_ns: int
    priority: int
    action: Callable[[float], None]
    count: int = 0
    overruns: int = 0
    max_lateness_ns: int = 0

    def deadline(self) -> int:
        """Run time of this task's next tick in ns."""
        return self.phase_ns + self.count * self.period_ns


@dataclass
class Lateness:
    """How late the ticks ran against their deadlines (wall clock only)."""

    ticks: int = 0
    total_ns: int = 0
    max_ns: int = 0
    overruns: int = 0

    @property
    def mean_s(self) -> float:
        return self.total_ns / self.ticks / NS if self.ticks else 0.0


OverrunHandler = Callable[[Task, float, int], None]


@dataclass
class Scheduler:
    """Runs periodic tasks in deadline order against a clock.

    Parameters
    ----------
    on_overrun : callable, optional
        ``on_overrun(task, t, missed)`` when a task skipped ``missed`` deadlines.
    """

    on_overrun: OverrunHandler | None = None
    lateness: Lateness = field(default_factory=Lateness)
    tasks: list[Task] = field(default_factory=list)
    _heap: list[tuple[int, int, int, Task]] = field(default_factory=list)
    _stop: bool = False
    stopped: bool = False

    def add(
        self,
        name: str,
        period: float,
        action: Callable[[float], None],
        *,
        phase: float = 0.0,
        priority: int = 0,
    ) -> Task:
        """Schedule ``action`` every ``period`` seconds from ``phase``."""
        period_ns, phase_ns = to_ns(period), to_ns(phase)
        if period_ns <= 0:
            raise ValueError(f"task {name!r}: period must be positive, got {period}")
        if phase_ns < 0:
            raise ValueError(f"task {name!r}: phase must not be negative, got {phase}")
        task = Task(name, period_ns, phase_ns, priority, action)
        self.tasks.append(task)
        heapq.heappush(self._heap, (phase_ns, priority, len(self.tasks), task))
        return task

    def stop(self) -> None:
        """End :meth:`run` after the task now running (safe from a signal handler)."""
        self._stop = True

    def run(self, until: float, clock: Clock) -> float:
        """Run every task whose deadline is before ``until`` seconds (end exclusive).

        Returns the run time reached in seconds (``until``, or earlier when
        stopped). Call again with a later ``until`` to continue.
        """
        end_ns = to_ns(until)
        heap, late = self._heap, self.lateness
        self._stop = False
        reached = None
        while heap and not self._stop:
            deadline, priority, seq, task = heap[0]
            if deadline >= end_ns:
                break
            lateness = clock.wait_until(deadline)
            if lateness:
                late.ticks += 1
                late.total_ns += lateness
                if lateness > late.max_ns:
                    late.max_ns = lateness
                if lateness > task.max_lateness_ns:
                    task.max_lateness_ns = lateness
                if lateness >= task.period_ns and deadline + task.period_ns < end_ns:
                    self._skip(task, deadline, lateness, end_ns)
                    deadline = task.deadline()
            task.action(deadline / NS)
            task.count += 1
            heapq.heapreplace(heap, (task.deadline(), priority, seq, task))
            reached = deadline
        self.stopped = self._stop
        if self._stop:
            return (reached if reached is not None else 0) / NS
        return until

    def _skip(self, task: Task, deadline: int, lateness: int, end_ns: int) -> None:
        """Drop the deadlines a late task has already missed (counted as overruns).

        The task then runs once for the newest deadline that has passed, but
        never for one at or after the end of this run.
        """
        missed = min(lateness // task.period_ns, (end_ns - 1 - deadline) // task.period_ns)
        task.count += missed
        task.overruns += missed
        self.lateness.overruns += missed
        if self.on_overrun is not None:
            self.on_overrun(task, deadline / NS, missed)
