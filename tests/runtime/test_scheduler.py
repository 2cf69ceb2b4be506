"""Scheduler: periods, ordering, and no drift over a simulated day."""

from __future__ import annotations

import time

import pytest
from hypothesis import given, settings, strategies as st

from sculptor.runtime.clock import NS, VirtualClock, WallClock
from sculptor.runtime.scheduler import Scheduler


def _recorder(log: list, name: str):
    return lambda t: log.append((t, name))


def test_each_task_runs_at_its_own_period():
    sched, log = Scheduler(), []
    sched.add("io", 0.1, _recorder(log, "io"))
    sched.add("reflex", 0.5, _recorder(log, "reflex"), priority=1)
    sched.add("light", 1.0, _recorder(log, "light"), priority=1)
    sched.add("fin", 5.0, _recorder(log, "fin"), priority=1)
    sched.run(10.0, VirtualClock())
    counts = {n: sum(1 for _, m in log if m == n) for n in ("io", "reflex", "light", "fin")}
    # deadlines 0, p, 2p ... up to but excluding 10 s
    assert counts == {"io": 100, "reflex": 20, "light": 10, "fin": 2}
    fin_times = [t for t, m in log if m == "fin"]
    assert fin_times == [0.0, 5.0]


def test_ties_run_by_priority_then_insertion_order():
    sched, log = Scheduler(), []
    sched.add("node-b", 0.5, _recorder(log, "node-b"), priority=1)
    sched.add("node-a", 0.5, _recorder(log, "node-a"), priority=1)
    sched.add("io", 0.1, _recorder(log, "io"), priority=0)
    sched.run(1.6, VirtualClock())
    at_15 = [m for t, m in log if t == 1.5]
    # 15 * 0.1 s meets 3 * 0.5 s exactly (integer ns), and I/O goes first
    assert at_15 == ["io", "node-b", "node-a"]
    times = [t for t, _ in log]
    assert times == sorted(times)


def test_no_drift_over_a_simulated_day():
    sched, last = Scheduler(), {}
    day = 86_400.0
    for name, period in (("io", 0.1), ("reflex", 0.5), ("light", 1.0), ("fin", 5.0), ("odd", 0.3)):
        sched.add(name, period, lambda t, n=name: last.__setitem__(n, t))
    reached = sched.run(day, VirtualClock())
    assert reached == day
    counts = {t.name: t.count for t in sched.tasks}
    assert counts == {"io": 864_000, "reflex": 172_800, "light": 86_400, "fin": 17_280, "odd": 288_000}
    # the last tick of every task falls exactly on its grid: phase + k * period
    assert last["io"] == 86_399.9 and last["fin"] == day - 5 and last["light"] == day - 1
    assert last["odd"] == (counts["odd"] - 1) * round(0.3 * NS) / NS


def test_run_continues_where_it_stopped_and_stop_ends_early():
    sched, log = Scheduler(), []
    sched.add("a", 1.0, _recorder(log, "a"))
    sched.run(2.0, VirtualClock())
    sched.run(4.0, VirtualClock())
    assert [t for t, _ in log] == [0.0, 1.0, 2.0, 3.0]

    sched2, seen = Scheduler(), []

    def stopper(t):
        seen.append(t)
        if t == 3.0:
            sched2.stop()

    sched2.add("s", 1.0, stopper)
    assert sched2.run(100.0, VirtualClock()) == 3.0
    assert seen == [0.0, 1.0, 2.0, 3.0]


def test_bad_periods_are_refused_with_the_task_name():
    with pytest.raises(ValueError, match="'x'.*positive"):
        Scheduler().add("x", 0.0, lambda t: None)


def test_wall_clock_keeps_its_grid_and_reports_overruns():
    """A task that sleeps past several deadlines is counted as overrunning, and the
    following ticks stay on the original grid (deadlines from the start), so the
    oversleep is not carried into the rest of the run. Machine-independent: sleep
    is never shorter than asked, so at least 6 deadlines are missed."""
    sched, starts, missed = Scheduler(on_overrun=lambda task, t, n: missed.append(n)), [], []
    clock = WallClock(speed=1.0)

    def slow(t):
        starts.append(t)
        if len(starts) == 2:
            time.sleep(0.15)  # wakes the next tick ~130 ms late: about 6 deadlines missed

    sched.add("slow", 0.02, slow)
    clock.start()
    sched.run(0.4, clock)
    assert all(abs(t * 50 - round(t * 50)) < 1e-9 for t in starts)  # every tick on the 20 ms grid
    assert sum(missed) >= 5 and sched.lateness.overruns == sum(missed)
    assert len(starts) + sum(missed) == 20  # each deadline either ran or was reported missed
    assert starts[-1] == pytest.approx(0.38)  # 0.38 + the oversleep had the schedule shifted


def test_a_task_late_at_the_end_of_a_run_never_ticks_past_it():
    sched, starts = Scheduler(), []
    clock = WallClock()

    def slow(t):
        starts.append(t)
        if t == 0.06:
            time.sleep(0.1)  # wakes after the run's end at 0.1 s

    sched.add("slow", 0.02, slow)
    clock.start()
    sched.run(0.1, clock)
    # machine-independent: a loaded machine may skip a deadline, but the last one before the
    # end always runs, nothing runs at or past it, and each deadline ran or was counted missed
    assert starts[-1] == pytest.approx(0.08) and all(t < 0.1 for t in starts)
    assert sched.tasks[0].count == 5 == len(starts) + sched.lateness.overruns


def test_scaled_wall_clock_never_wakes_a_tick_before_its_scaled_deadline():
    clock, sched, woke = WallClock(speed=20.0), Scheduler(), []
    sched.add("a", 0.1, lambda t: woke.append((t, time.perf_counter_ns())))
    clock.start()
    sched.run(1.0, clock)
    # on a loaded machine a 5 ms deadline can pass unserved: then it is counted missed, never run early
    grid = [k / 10 for k in range(10)]
    ran = [t for t, _ in woke]
    assert all(any(t == pytest.approx(g) for g in grid) for t in ran) and ran == sorted(ran)
    assert sched.tasks[0].count == len(grid) == len(ran) + sched.lateness.overruns and ran[0] == 0.0
    assert all(wall >= clock.wall_target(round(t * NS)) for t, wall in woke)  # 0.1 s of run time is 5 ms of wall
    with pytest.raises(ValueError, match="positive"):
        WallClock(speed=0)

periods = st.lists(
    st.tuples(st.integers(1, 5000).map(lambda ms: ms / 1000), st.integers(0, 3000).map(lambda ms: ms / 1000),
              st.integers(0, 2)),
    min_size=1, max_size=6,
)


@settings(max_examples=60, deadline=None)
@given(tasks=periods, until=st.integers(1, 60))
def test_any_mix_of_rates_runs_in_deadline_order_on_exact_grids(tasks, until):
    sched, log = Scheduler(), []
    for i, (period, phase, prio) in enumerate(tasks):
        sched.add(f"t{i}", period, lambda t, i=i: log.append((t, i)), phase=phase, priority=prio)
    sched.run(float(until), VirtualClock())
    keys = [(round(t * NS), tasks[i][2]) for t, i in log]
    assert keys == sorted(keys)  # by time, then priority
    for i, (period, phase, _) in enumerate(tasks):
        times = [t for t, j in log if j == i]
        expected = [(round(phase * NS) + k * round(period * NS)) / NS for k in range(len(times))]
        assert times == expected
        # every deadline before `until` ran, none at or after it
        assert len(times) == max(0, -(-(round(until * NS) - round(phase * NS)) // round(period * NS)))
