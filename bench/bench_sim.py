"""Benchmark of the simulated sculpture: cost of one exchange and of whole simulated runs.

    python bench/bench_sim.py            # all figures
    python bench/bench_sim.py --quick    # fewer repeats

Prints medians with the spread (min..max) over repeats. Times are CPU
seconds of this process (time.process_time), so other jobs on a shared
machine do not inflate them. Figures and the machine are kept in
docs/benchmarks.md, section "sim".
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from sculptor.backends.sim import SimBackend, parse_scenario
from sculptor.backends.sim.generate import generated_testbed

VISITOR = parse_scenario('[[visitor]]\npath = [{at = 0, near = "c1.f1.ir_f", distance = 1.0}, {at = 1e6, near = "c1.f1.ir_f", distance = 0.1}]\n')


def _backend(clusters: int, scenario=None) -> tuple[SimBackend, dict[str, dict[str, float]]]:
    sculpture = generated_testbed(clusters)
    backend = SimBackend(scenario)
    backend.start_sculpture(sculpture, 1)
    rng = np.random.default_rng(0)
    outputs: dict[str, dict[str, float]] = {}
    for d in sculpture.devices:
        if d.is_output:
            outputs.setdefault(d.board, {})[d.channels[0]] = float(rng.uniform(0, 0.6))
    return backend, outputs


def _spread(samples: list[float]) -> str:
    return f"median {statistics.median(samples):8.2f}  (min {min(samples):.2f} .. max {max(samples):.2f})"


def exchange_cost(repeats: int, n: int = 5000) -> None:
    """Microseconds per exchange of one test-bed board when every exchange is at a new time.

    Each such exchange pays a whole physics pass over the 4-board test bed;
    in a run the pass is shared by the boards exchanged at the same instant.
    """
    for label, scenario in (("empty room", None), ("visitor in view", VISITOR)):
        backend, outputs = _backend(4, scenario)
        samples, t = [], 0.0
        for _ in range(repeats):
            start = time.process_time()
            for _ in range(n):
                t += 0.05
                backend.exchange("c1", outputs["c1"], t)
            samples.append((time.process_time() - start) / n * 1e6)
        print(f"physics pass (4 boards) + one board's exchange, {label:16s} us: {_spread(samples)}")


def whole_run(clusters: int, seconds: float, io_period: float, repeats: int) -> None:
    """Wall time of ``seconds`` simulated, every board exchanged every ``io_period``."""
    build, wall = [], []
    for _ in range(repeats):
        start = time.process_time()
        backend, outputs = _backend(clusters)
        build.append(time.process_time() - start)
        cycles = round(seconds / io_period)
        start = time.process_time()
        for k in range(1, cycles + 1):
            t = k * io_period
            for board, levels in outputs.items():
                backend.exchange(board, levels, t)
        wall.append(time.process_time() - start)
    nodes = 15 * clusters
    exchanges = round(seconds / io_period) * clusters
    per = [w / exchanges * 1e6 for w in wall]
    factor = [seconds / w for w in wall]
    print(f"{nodes:6d} nodes ({clusters} boards), {seconds:g} s at {io_period:.3g} s cycles: "
          f"start s: {_spread(build)}; run s: {_spread(wall)}; us/exchange: {_spread(per)}; "
          f"x real time: {_spread(factor)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    repeats = 3 if args.quick else 7
    exchange_cost(repeats)
    whole_run(4, 900.0, 1 / 15, repeats)  # the runtime's I/O period for the test bed (15 Hz)
    whole_run(4, 900.0, 0.1, repeats)
    whole_run(40, 90.0, 0.1, max(3, repeats // 2))
    whole_run(400, 10.0, 0.1, 3)
    whole_run(4000, 1.0, 0.1, 1 if args.quick else 3)


if __name__ == "__main__":
    main()
