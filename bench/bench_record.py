"""Recording overhead on the tick loop: `python bench/bench_record.py`.

First the real thing: the 900 s simulation of examples/testbed.sculpt
(60 nodes, ~58,000 node ticks), once with a sink that drops the records and
once recording every tick through the Recorder (including close, i.e. until
the last row is on disk). Then a stand-in tick loop of the same size whose
per-tick work costs about what a simulated node tick costs (~31 us), to see
the recorder's share without the simulation's own variance.

Prints medians and spreads over repeats of the wall time and of this
process's CPU time: the writer process runs on the other core, so on a
loaded machine the CPU figure is the steadier measure of what the tick loop
itself pays, and the wall figure shows the contention.
"""

from __future__ import annotations

import argparse
import os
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


def testbed(path: Path | None) -> tuple[float, float, int]:
    """Wall and CPU seconds of the 900 s simulation of examples/testbed.sculpt, recorded into ``path`` or not."""
    from sculptor.lang import compile_file
    from sculptor.runtime.simulate import simulate

    graph = compile_file(Path(__file__).resolve().parents[1] / "examples" / "testbed.sculpt").graph
    sink = Recorder.create(path, SessionInfo(graph=graph, seed=0, backend="sim")) if path else NullSink()
    start, cpu = time.perf_counter(), time.process_time()
    summary = simulate(graph, duration=900.0, seed=0, sink=sink)
    return time.perf_counter() - start, time.process_time() - cpu, summary.node_ticks


def _report(title: str, n: int, bare: list[tuple[float, float]], recorded: list[tuple[float, float]]) -> None:
    print(title)
    for i, what in enumerate(("wall", "tick-loop CPU")):
        b, r = [x[i] for x in bare], [x[i] for x in recorded]
        mb, mr = statistics.median(b), statistics.median(r)
        print(f"  {what}:")
        print(f"    no recorder : median {mb:.3f} s  (min {min(b):.3f}, max {max(b):.3f})")
        print(f"    recording   : median {mr:.3f} s  (min {min(r):.3f}, max {max(r):.3f})")
        print(f"    overhead    : {(mr - mb) / n * 1e6:.2f} us per row, {100 * (mr - mb) / mb:.1f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=58_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"load average at start: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        runs = [(testbed(None), testbed(Path(tmp) / f"tb{k}.sqlite")) for k in range(args.repeat)]
    n = runs[0][0][2]
    _report(f"examples/testbed.sculpt, 900 s simulated, {n} node ticks, {args.repeat} repeats",
            n, [b[:2] for b, _ in runs], [r[:2] for _, r in runs])
    bare, recorded = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            bare.append(loop(args.ticks, NullSink()))
            recorded.append(loop(args.ticks, Recorder.create(Path(tmp) / f"run{k}.sqlite", SessionInfo())))
    _report(f"stand-in tick loop, {args.ticks} node ticks, {args.repeat} repeats", args.ticks, bare, recorded)
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
