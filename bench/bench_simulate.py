"""Benchmark of `sculptor simulate`: the 60-node test bed and generated sculptures up to 60,000 nodes.

    python bench/bench_simulate.py            # everything (several minutes on 2 cores)
    python bench/bench_simulate.py --quick    # the test bed once, scaling to 6,000 nodes

Scaling sizes are whole test-bed clusters of 15 nodes: 600, 6,000, 10,005
(the "10,000 nodes keep up with real time" target) and 60,000.

Prints, for each case, the median and the spread (min-max) of wall time,
real-time factor (simulated seconds per wall second) and node ticks per
wall second, and what one I/O cycle of the test bed costs without any node
ticking (the runtime's and the sim's share of a run, engines left out). The test bed is examples/testbed.sculpt when it compiles,
else the generated test bed of bench/sculptures.py (same 60 nodes).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from sculptures import testbed_graph  # noqa: E402

from sculptor.backends.sim import SimBackend  # noqa: E402
from sculptor.runtime import Runtime, simulate  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def testbed():
    """The 60-node test bed: compiled from examples/testbed.sculpt if possible."""
    path = ROOT / "examples" / "testbed.sculpt"
    if path.is_file():
        try:
            from sculptor.lang import compile_file

            result = compile_file(str(path))
            if result.graph is not None:
                Runtime(result.graph, SimBackend())  # builds every engine: refuses a graph it cannot run
                return result.graph, str(path.relative_to(ROOT))
            why = "it does not compile"
        except (ImportError, ValueError) as exc:
            why = str(exc)
        print(f"note: examples/testbed.sculpt not used ({why})", file=sys.stderr)
    return testbed_graph(4), "bench/sculptures.py testbed_graph(4)"


def spread(values: list[float], fmt: str) -> str:
    """median [min - max]"""
    return f"{format(statistics.median(values), fmt)} [{format(min(values), fmt)} - {format(max(values), fmt)}]"


def run_case(graph, duration: float, engine: str, repeats: int, chunk: float) -> dict[str, list[float]]:
    """``repeats`` runs: wall time and real-time factor of each whole run (engine start-up
    included), and ticks/s and real-time factor of every ``chunk`` of simulated time after
    the first (the steady state)."""
    walls, rtfs, tps, steady = [], [], [], []
    for r in range(repeats):
        marks: list[tuple[float, int]] = []
        t0 = time.perf_counter()
        s = simulate(graph, SimBackend(), duration=duration, seed=r, engine=engine, chunk=chunk,
                     progress=lambda p: marks.append((time.perf_counter(), p.node_ticks)))
        walls.append(time.perf_counter() - t0)
        rtfs.append(s.real_time_factor)
        for (t_a, n_a), (t_b, n_b) in zip(marks, marks[1:]):
            tps.append((n_b - n_a) / (t_b - t_a))
            steady.append(chunk / (t_b - t_a))
    return {"wall": walls, "rtf": rtfs, "tps": tps, "steady": steady}


def io_cycles(graph, repeats: int) -> list[float]:
    """Microseconds per I/O cycle (drivers, clamp, exchange, samples) over 900 s of cycles,
    with random node targets changed once a second so the drivers and wires work."""
    rt = Runtime(graph, SimBackend(), seed=0)
    rt.start()
    rng = np.random.default_rng(0)
    n = round(900.0 / rt.io_period)
    per = round(1.0 / rt.io_period)
    result = []
    for r in range(repeats):
        t0 = time.perf_counter()
        for k in range(n):
            if k % per == 0:
                rt.io.targets[:] = rng.random(len(rt.io.targets))
            rt.io((r * n + k) * rt.io_period)
        result.append((time.perf_counter() - t0) / n * 1e6)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one test-bed run, scaling up to 6,000 nodes")
    args = parser.parse_args()

    graph, source = testbed()
    repeats = 1 if args.quick else 3
    print(f"test bed: {len(graph.nodes)} nodes, {len(graph.boards)} boards ({source}), 900 s simulated, {repeats} runs")
    for engine in ("cbla", "prescribed"):
        res = run_case(graph, 900.0, engine, repeats, chunk=90.0)
        print(f"  {engine:10s} wall {spread(res['wall'], '.2f')} s   real-time factor {spread(res['rtf'], '.0f')}x   "
              f"steady ticks/s {spread(res['tps'], ',.0f')}")
    io = io_cycles(graph, 3)
    rate = 1.0 / Runtime(graph, SimBackend()).io_period
    print(f"  I/O cycle alone ({rate:g} Hz): {spread(io, '.1f')} us, {statistics.median(io) * rate * 900 / 1e6:.2f} s per 900 s")

    sizes = (600, 6_000) if args.quick else (600, 6_000, 10_005, 60_000)
    print("scaling: generated test-bed clusters of 15 nodes, one board each")
    for n in sizes:
        g = testbed_graph(n // 15)
        duration = {600: 60.0, 6_000: 20.0, 10_005: 10.0, 60_000: 5.0}[n]
        for engine in ("cbla", "prescribed"):
            res = run_case(g, duration, engine, 1, chunk=duration / 5)
            print(f"  {n:>6,} nodes {engine:10s} {duration:4.0f} s simulated: wall {res['wall'][0]:6.1f} s "
                  f"(real-time factor {res['rtf'][0]:.2f}x with start-up)   steady: ticks/s {spread(res['tps'], ',.0f')}   "
                  f"real-time factor {spread(res['steady'], '.2f')}x")


if __name__ == "__main__":
    main()
