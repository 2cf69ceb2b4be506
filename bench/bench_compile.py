"""Compiler benchmarks, whole processes (issue 2, issue 18 "Scale of the compiler").

Every figure is a whole `sculptor` process (interpreter start, imports,
cached grammar tables, every pass, writing the output), as a user meets it:

1. `sculptor validate examples/testbed.sculpt` (target < 0.3 s).
2. A test-bed-shaped sculpture of 10,005 nodes: examples/testbed.sculpt with
   667 clusters instead of 4 (templates and `repeat`, as a large sculpture is
   written): `validate` (target < 2 s), `compile -o graph.json` (target < 3 s)
   and `fmt --check`.
3. The same 667 clusters written out flat, every declaration spelt out
   (5.9 MB of text, what a generator produces; without the 15 links between
   clusters): `validate`, `compile -o` and `fmt --check`, where parsing
   dominates.

Run:  python bench/bench_compile.py [--runs 15] [--big-runs 5] [--clusters 667] [--skip-flat] [--skip-templated]
Prints the median and the spread (min, max, interquartile range) of the wall
time and of the CPU time of each, the size of the compiled graph and the
load average around the runs.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TESTBED = ROOT / "examples" / "testbed.sculpt"


def testbed_sculpture(clusters: int) -> str:
    """examples/testbed.sculpt with `clusters` clusters of 15 nodes (and a Random Mode request that fits)."""
    text = TESTBED.read_text(encoding="utf-8")
    for old, new in (("repeat i in 1..4 {", f"repeat i in 1..{clusters} {{"),
                     ("random(111, seed = 2016)", f"random({15 * clusters + 51}, seed = 2016)")):
        if old not in text:
            raise SystemExit(f"examples/testbed.sculpt no longer contains {old!r}; update bench/bench_compile.py")
        text = text.replace(old, new)
    return text


def _fin(j: int, x0: float) -> list[str]:
    """One Fin unit of the test bed (devices, drivers, two Half-Fin and two Reflex nodes), spelt out."""
    x = x0 + 0.6 * j
    f, nxt, prv = f"f{j}", f"f{(j + 1) % 3}", f"f{(j + 2) % 3}"
    lines = [
        f'    ir_proximity {f}_ir_f {{ pin = "A{2 * j}"  range = 0..4095  position = ({x:g}, 0, 2.2) }}',
        f'    ir_proximity {f}_ir_s {{ pin = "A{2 * j + 1}"  range = 0..4095  position = ({x:g}, 0, 1.6) }}',
        f'    accelerometer {f}_acc {{ pin = "mux{j}"  address = 0x53  range = -2..2  position = ({x:g}, 0, 2.2) }}',
    ]
    for side, pin, dx in (("l", 4 * j, -0.1), ("r", 4 * j + 1, 0.1)):
        lines.append(f'    sma_wire {f}_sma_{side} {{ pin = "pwm{pin}"  max_on_time = 2 s  cooldown = 10 s  '
                     f'position = ({x + dx:g}, 0, 2.2) }}')
    lines += [
        f'    vibration_motor {f}_motor {{ pin = "pwm{4 * j + 2}"  position = ({x:g}, 0, 1.6) }}',
        f'    led {f}_leds {{ pin = "pwm{4 * j + 3}"  position = ({x:g}, 0.05, 1.6) }}',
        f"    sma_controller {f}_ctl_l {{ drives = {f}_sma_l  k_heat = 1.0  k_cool = 0.22  kp = 12  ki = 0.0001 }}",
        f"    sma_controller {f}_ctl_r {{ drives = {f}_sma_r  k_heat = 1.0  k_cool = 0.22  kp = 12  ki = 0.0001 }}",
        f"    led_driver {f}_motor_drv {{ drives = {f}_motor  rate = 0.1 }}",
        f"    led_driver {f}_leds_drv {{ drives = {f}_leds  rate = 0.1 }}",
    ]
    for side, other in (("l", nxt), ("r", prv)):
        lines += [f"    node {f}_hf_{side} : half_fin {{", f"        output = {f}_ctl_{side}",
                  f"        inputs = [{f}_ir_f, {f}_acc.x, {f}_acc.y]", "        cbla { }", "        prescribed {",
                  f"            when {f}_ir_f > 1000 until {f}_ir_f < 800 unless {f}_ir_s < 800 and {other}_ir_s > 1000"
                  " { set 100 % }",
                  "            random(every = 1 s, probability = cluster) { set 100 %, hold 1.5 s }",
                  "        }", "    }"]
    for name, out in (("rm", "motor_drv"), ("rl", "leds_drv")):
        lines += [f"    node {f}_{name} : reflex {{", f"        output = {f}_{out}", f"        inputs = [{f}_ir_s]",
                  "        cbla { }", "        prescribed {",
                  f"            when {f}_ir_s > 1000 until {f}_ir_s < 800 {{ pulse 100 %, on 1 s, off 1 s }}",
                  "            otherwise { off }", "        }", "    }"]
    return lines


def _light(j: int, x0: float) -> list[str]:
    """One Light unit of the test bed, spelt out."""
    x = x0 + 0.6 * j + 0.3
    u, left, right = f"l{j}", f"l{(j + 2) % 3}", f"l{(j + 1) % 3}"
    return [
        f'    ambient_light {u}_als {{ pin = "A{6 + j}"  range = 0..4095  position = ({x:g}, 0.4, 2.0) }}',
        f'    high_power_led {u}_led {{ pin = "pwm{12 + j}"  position = ({x:g}, 0.4, 2.0) }}',
        f"    led_driver {u}_drv {{ drives = {u}_led  rate = 0.05 }}",
        f"    node {u}_light : light {{", f"        output = {u}_drv", f"        inputs = [{u}_als]", "        cbla { }",
        "        prescribed {",
        f"            when f{j}_ir_f > 1000 until f{j}_ir_f < 800 {{ set 100 %, hold 3 s }}",
        "            otherwise { off }",
        f"            random(every = 1 s, probability = cluster, neighbours = [{left}_light, {right}_light], "
        "neighbour_probability = 5 %) { set 100 %, hold 3 s }",
        "        }", "    }",
    ]


def flat_testbed_sculpture(clusters: int) -> str:
    """The test bed's clusters with every declaration written out (no templates, no repeat)."""
    lines = ['sculpture "flat test bed" { default_links = spatial }', ""]
    for k in range(1, clusters + 1):
        x0 = 3.0 * (k - 1)
        lines += [f"cluster c{k} {{", f'    board teensy {{ serial = "{200000 + k}"  protocol = 1 }}']
        for j in range(3):
            lines += _fin(j, x0) + _light(j, x0)
        lines += ["    activity act { active_above = 50 %  peak = 0.5  mean = 4.5  sigma = 0.9  clamp = 0..0.5 }",
                  "    links spatial {"]
        for j in range(3):
            f, nxt, prv = f"f{j}", f"f{(j + 1) % 3}", f"f{(j + 2) % 3}"
            lines += [f"        {f}_hf_l <- {f}_rl", f"        {f}_hf_r <- {nxt}_rm", f"        {f}_rl <- {f}_hf_l, l{j}_light",
                      f"        {f}_rm <- {prv}_hf_r, l{j}_light", f"        l{j}_light <- {f}_rm, {f}_rl"]
        lines += ["    }", "}", ""]
    lines.append(f"links random_mode {{ random({15 * clusters + 51}, seed = 2016) }}")
    return "\n".join(lines) + "\n"


def _command() -> list[str]:
    exe = Path(sys.executable).with_name("sculptor")
    return [str(exe)] if exe.exists() else [sys.executable, "-c", "from sculptor.cli import main; main()"]


def _env() -> dict[str, str]:
    """The environment of the timed processes: with bytecode caches, as on a user's machine."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def timed_process(args: list[str], runs: int, ok: tuple[int, ...] = (0,)) -> tuple[list[float], list[float]]:
    """Wall seconds and CPU seconds (user + system) of `runs` whole `sculptor ARGS`
    processes, after one warm-up run. On a shared machine the CPU time is the
    steadier figure: other work stretches the wall time, not the CPU time."""
    cmd = _command() + args
    # The warm-up builds the grammar cache and the bytecode caches, as any
    # second run on a user's machine has them.
    first = subprocess.run(cmd, capture_output=True, text=True, check=False, env=_env())
    if first.returncode not in ok:
        raise SystemExit(f"{' '.join(args)} exited {first.returncode}:\n{first.stderr[-2000:]}")
    wall, cpu = [], []
    for _ in range(runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=False, env=_env())
        wall.append(time.perf_counter() - t0)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return wall, cpu


def spread(samples: list[float]) -> str:
    q = statistics.quantiles(samples, n=4) if len(samples) >= 2 else [samples[0]] * 3
    return (f"median {statistics.median(samples):.3f} s  min {min(samples):.3f}  max {max(samples):.3f}  "
            f"IQR {q[2] - q[0]:.3f}  (n={len(samples)})")


def report(label: str, args: list[str], runs: int, ok: tuple[int, ...] = (0,)) -> None:
    wall, cpu = timed_process(args, runs, ok)
    print(f"{label}\n    wall {spread(wall)}\n    cpu  {spread(cpu)}   [{_load()}]", flush=True)


def _load() -> str:
    return "load {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def bench_file(label: str, path: Path, runs: int) -> None:
    graph = path.with_suffix(".json")
    report(f"{label} validate", ["validate", str(path)], runs)
    report(f"{label} compile -o", ["compile", str(path), "-o", str(graph)], runs)
    print(f"    graph {graph.stat().st_size / 1e6:.1f} MB", flush=True)
    report(f"{label} fmt --check", ["fmt", "--check", str(path)], runs, ok=(0, 1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=15, help="process runs of validate of the test bed")
    ap.add_argument("--big-runs", type=int, default=5, help="process runs of each command on the large files")
    ap.add_argument("--clusters", type=int, default=667, help="test-bed clusters (15 nodes each) in the large files")
    ap.add_argument("--skip-flat", action="store_true", help="leave out the flat file")
    ap.add_argument("--skip-templated", action="store_true", help="leave out the test bed and the templated file")
    args = ap.parse_args()
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} cores, {_load()}")
    with tempfile.TemporaryDirectory() as tmp:
        if not args.skip_templated:
            report("validate examples/testbed.sculpt", ["validate", str(TESTBED)], args.runs)
            templated = Path(tmp) / "testbed-large.sculpt"
            templated.write_text(testbed_sculpture(args.clusters), encoding="utf-8")
            bench_file(f"test bed x {args.clusters} clusters (templated)", templated, args.big_runs)
        if not args.skip_flat:
            flat = Path(tmp) / "testbed-flat.sculpt"
            flat.write_text(flat_testbed_sculpture(args.clusters), encoding="utf-8")
            bench_file(f"test bed x {args.clusters} clusters (flat, {flat.stat().st_size / 1e6:.1f} MB)", flat,
                       args.big_runs)


if __name__ == "__main__":
    main()
