"""Compiler benchmarks (issue 2).

1. `sculptor validate examples/testbed.sculpt` as a whole process (interpreter
   start, imports, grammar cache, all passes): target under 0.3 s.
2. A generated sculpture of N nodes (default 10,000) compiled in-process:
   target under 5 s.

Run:  python bench/bench_compile.py [--runs 15] [--nodes 10000]
Prints the median and the spread (min, max, interquartile range) of each.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def generated_sculpture(n_nodes: int) -> str:
    """N Light units (LED + light sensor + node) on boards of 60 nodes, in a ring of links."""
    per_board = 60
    boards = (n_nodes + per_board - 1) // per_board
    lines = ['sculpture "generated"', "", "template light_unit(j, x) {",
             "    ambient_light als { pin = 2 * j  position = (x, 0, 2) }",
             "    high_power_led led { pin = 2 * j + 1  position = (x, 0.1, 2) }",
             "    led_driver drv { drives = led }",
             "    node light : light { output = drv  inputs = [als]  period = 1 s }",
             "}", ""]
    for b in range(boards):
        count = min(per_board, n_nodes - b * per_board)
        lines += [f"cluster c{b} {{",
                  f'    board teensy {{ serial = "{100000 + b}"  protocol = 1 }}',
                  f"    repeat j in 0..{count - 1} {{ use light_unit(j = j, x = {b} * 60 + j) as \"u{{j}}\" }}",
                  "}"]
    lines.append("links ring {")
    for b in range(boards):
        count = min(per_board, n_nodes - b * per_board)
        for j in range(count):
            nxt = (j + 1) % count
            lines.append(f"    c{b}.u{j}.light -> c{b}.u{nxt}.light")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _spread(samples: list[float]) -> str:
    q = statistics.quantiles(samples, n=4) if len(samples) >= 2 else [samples[0]] * 3
    return (f"median {statistics.median(samples):.3f} s  min {min(samples):.3f}  max {max(samples):.3f}  "
            f"IQR {q[2] - q[0]:.3f}  (n={len(samples)})")


def bench_validate_process(runs: int) -> list[float]:
    cmd = [sys.executable, "-m", "sculptor.cli", "validate", str(ROOT / "examples" / "testbed.sculpt")]
    exe = Path(sys.executable).with_name("sculptor")
    if exe.exists():
        cmd = [str(exe), "validate", str(ROOT / "examples" / "testbed.sculpt")]
    subprocess.run(cmd, check=True, capture_output=True)  # warm the grammar cache once
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return times


def bench_generated(n_nodes: int, runs: int) -> tuple[list[float], int]:
    from sculptor.lang import compile_file

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "generated.sculpt"
        path.write_text(generated_sculpture(n_nodes))
        times, nodes = [], 0
        for _ in range(runs):
            t0 = time.perf_counter()
            result = compile_file(str(path))
            times.append(time.perf_counter() - t0)
            if result.graph is None:
                raise SystemExit("generated sculpture did not compile:\n"
                                 + "\n".join(d.message for d in result.diagnostics[:5]))
            nodes = len(result.graph.nodes)
    return times, nodes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=15, help="process runs of validate")
    ap.add_argument("--nodes", type=int, default=10_000, help="nodes in the generated sculpture")
    ap.add_argument("--compile-runs", type=int, default=3)
    args = ap.parse_args()
    print(f"validate examples/testbed.sculpt (whole process): {_spread(bench_validate_process(args.runs))}")
    times, nodes = bench_generated(args.nodes, args.compile_runs)
    print(f"compile generated sculpture of {nodes} nodes: {_spread(times)}")


if __name__ == "__main__":
    main()
