"""Recording overhead on the tick loop: `python bench/bench_record.py`.

Runs a stand-in tick loop of the 60-node test bed's size (58,000 node ticks,
the 900 s simulation) whose per-tick work costs about what the simulation
costs per node tick (~31 us: 1.8 s / 58,000), once with a sink that drops the records and once
recording every tick through the Recorder (including close, i.e. until the
last row is on disk). Prints medians and spreads over repeats of the wall time and of this
process's CPU time (the writer process runs on the other core; on a loaded
machine the CPU figure is the steadier measure of what the tick loop pays),
the overhead per row and as a share of the loop.
"""

from __future__ import annotations

import argparse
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=58_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    bare, recorded = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            bare.append(loop(args.ticks, NullSink()))
            recorded.append(loop(args.ticks, Recorder.create(Path(tmp) / f"run{k}.sqlite", SessionInfo())))
    print(f"{args.ticks} node ticks, {args.repeat} repeats")
    for i, what in enumerate(("wall", "tick-loop CPU")):
        b, r = [x[i] for x in bare], [x[i] for x in recorded]
        mb, mr = statistics.median(b), statistics.median(r)
        print(f"{what}:")
        print(f"  no recorder : median {mb:.3f} s  (min {min(b):.3f}, max {max(b):.3f})")
        print(f"  recording   : median {mr:.3f} s  (min {min(r):.3f}, max {max(r):.3f})")
        print(f"  overhead    : {(mr - mb) / args.ticks * 1e6:.2f} us per row, {100 * (mr - mb) / mb:.1f} % of the loop")


if __name__ == "__main__":
    main()
