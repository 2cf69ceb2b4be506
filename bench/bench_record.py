"""Recording overhead on the tick loop: `python bench/bench_record.py`.

First the real thing: the 900 s simulation of examples/testbed.sculpt
(60 nodes, ~58,000 node ticks) in three ways, interleaved in every repeat
(the order rotating): without a sink (as bench_simulate.py and ``--no-log``
run it: no records are built), with a sink that drops the records (what
building them costs), and recording every tick through the Recorder
(including close, i.e. until the last row is on disk). Then a stand-in tick
loop of the same size whose per-tick work costs about what a simulated node
tick costs (~31 us), to see the recorder's share without the simulation's
own variance.

Prints medians and spreads over repeats of the wall time and of this
process's CPU time, and the writer process's own CPU time: it runs on the
other core, where (on this 2-core virtual machine) it still slows the
simulation down, and on a loaded machine it competes with other work.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from sculptor.record import Recorder, SessionInfo
from sculptor.runtime.records import TickRecord

NODES = [f"c{c}.{kind}{j}" for c in range(1, 5) for j in range(3) for kind in ("light", "hfl", "hfr", "rxm", "rxl")]


def _work(rng: np.random.Generator, state: np.ndarray) -> np.ndarray:
    """About 30 us of numpy and Python, like one node tick of the simulation."""
    for _ in range(6):
        state = np.clip(state + 0.01 * rng.standard_normal(state.shape), 0.0, 1.0)
    return state


class NullSink:
    """What a run without a recorder pays: the records are built, then dropped."""

    def tick(self, record: TickRecord) -> None:
        pass

    def close(self) -> None:
        pass


def loop(n_ticks: int, sink) -> tuple[float, float]:
    """Wall and CPU seconds of this process for ``n_ticks`` node ticks, sink included (closed at the end)."""
    rng = np.random.default_rng(1)
    state = np.full(4, 0.5)
    start, cpu = time.perf_counter(), time.process_time()
    for i in range(n_ticks):
        state = _work(rng, state)
        s = state.tolist()
        sink.tick(TickRecord(time=i / 60, node=NODES[i % 60], engine="cbla", sensors=s, output=s[0],
                             prediction=s, error=0.01, region=i % 3, regions=3, action_value=0.001,
                             best_action=s[1], epsilon=0.3, explored=False, relative_action_value=1.2,
                             m_max=0.9, idle=False))
    sink.close()
    return time.perf_counter() - start, time.process_time() - cpu


#: The test bed's three ways to run (see the module docstring).
ARMS = ("no sink", "records dropped", "recording")


def testbed(arm: str, path: Path) -> tuple[float, float, float, int]:
    """Wall and CPU seconds of the 900 s simulation of examples/testbed.sculpt run as ``arm``,
    the CPU seconds of the writer process (0 without one), and the node ticks."""
    from sculptor.lang import compile_file
    from sculptor.runtime.simulate import simulate

    graph = compile_file(Path(__file__).resolve().parents[1] / "examples" / "testbed.sculpt").graph
    sink = None
    if arm == "records dropped":
        sink = NullSink()
    elif arm == "recording":
        sink = Recorder.create(path, SessionInfo(graph=graph, seed=0, backend="sim"))
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    start, cpu = time.perf_counter(), time.process_time()
    summary = simulate(graph, duration=900.0, seed=0, sink=sink)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    writer = after.ru_utime + after.ru_stime - children.ru_utime - children.ru_stime
    return wall, cpu, writer, summary.node_ticks


def _spread(values: list[float]) -> str:
    return f"median {statistics.median(values):.3f} s  (min {min(values):.3f}, max {max(values):.3f})"


def _report(title: str, n: int, runs: dict[str, list[tuple[float, ...]]]) -> None:
    """Each arm's wall and CPU time, and the last arm's overhead over each earlier one."""
    print(title)
    *others, last = runs
    for i, what in enumerate(("wall", "tick-loop CPU")):
        print(f"  {what}:")
        medians = {arm: statistics.median(r[i] for r in rows) for arm, rows in runs.items()}
        for arm, rows in runs.items():
            print(f"    {arm:16}: {_spread([r[i] for r in rows])}")
        for arm in others:
            d = medians[last] - medians[arm]
            print(f"    {last} over {arm}: {d / n * 1e6:.2f} us per row, {100 * d / medians[arm]:+.1f} %")
    if len(runs[last][0]) > 2:
        print(f"  writer process CPU: {_spread([r[2] for r in runs[last]])}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=58_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"load average at start: {os.getloadavg()[0]:.2f}")
    runs: dict[str, list[tuple[float, ...]]] = {arm: [] for arm in ARMS}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            order = ARMS[k % 3:] + ARMS[:k % 3]
            for arm in order:
                runs[arm].append(testbed(arm, Path(tmp) / f"tb{k}.sqlite"))
    n = runs["recording"][0][3]
    _report(f"examples/testbed.sculpt, 900 s simulated, {n} node ticks, {args.repeat} repeats", n, runs)
    print(f"load average after the test bed: {os.getloadavg()[0]:.2f}")
    loops: dict[str, list[tuple[float, ...]]] = {"records dropped": [], "recording": []}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            loops["records dropped"].append(loop(args.ticks, NullSink()))
            loops["recording"].append(loop(args.ticks, Recorder.create(Path(tmp) / f"run{k}.sqlite", SessionInfo())))
    _report(f"stand-in tick loop, {args.ticks} node ticks, {args.repeat} repeats", args.ticks, loops)
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
