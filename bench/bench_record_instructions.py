"""Recording's cost to the simulating process in instructions and cache misses: `python bench/bench_record_instructions.py`.

Wall time on this shared machine moves by 10-30 % from minute to minute
(bench_record.py), more than the margin it is meant to show. Instructions
and simulated cache misses do not: this runs the test-bed simulation under
valgrind's cachegrind (the writer process runs natively beside it,
unmeasured), without a sink and recording every tick, each for 30 s and for
330 s of run time. The difference between the two lengths cancels start-up,
compiling and the recorder's opening, leaving what 300 simulated seconds
cost each way. The simulated caches are 32 KiB L1s and a 1 MiB last level
(the size of one core's L2 here), so "L2 misses" counts what the recording's
copies and objects push out of a core's private cache: each costs an L3
access (tens of cycles) that the instruction count does not show.
Takes ~6 minutes; needs valgrind (Debian package valgrind).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

TESTBED = Path(__file__).resolve().parents[1] / "examples" / "testbed.sculpt"
SHORT, LONG = 30.0, 330.0


def child(arm: str, duration: float) -> None:
    """The measured run (in the process valgrind runs)."""
    from sculptor.backends.sim import SimBackend
    from sculptor.lang import compile_file
    from sculptor.record import Recorder, SessionInfo
    from sculptor.runtime.simulate import simulate

    graph = compile_file(TESTBED).graph
    with tempfile.TemporaryDirectory() as tmp:
        sink = None
        if arm == "recording":
            sink = Recorder.create(Path(tmp) / "run.sqlite", SessionInfo(graph=graph, seed=0, backend="sim"))
        simulate(graph, SimBackend(), duration=duration, seed=0, sink=sink)


#: cachegrind's events, summed into what is reported: instructions, L1 misses, last-level (L2-sized) misses.
_EVENTS = {"instructions": ("Ir",), "L1 misses": ("I1mr", "D1mr", "D1mw"), "L2 misses": ("ILmr", "DLmr", "DLmw")}


def counts_of(arm: str, duration: float) -> dict[str, int]:
    """What the simulating process (all its threads) executed and missed, as cachegrind counts them."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cachegrind.out"
        env = {**os.environ, "PYTHONHASHSEED": "0", "OPENBLAS_NUM_THREADS": "1"}
        subprocess.run(["valgrind", "--tool=cachegrind", "--cache-sim=yes", "--I1=32768,8,64", "--D1=32768,8,64",
                        "--LL=1048576,16,64", f"--cachegrind-out-file={out}", sys.executable, __file__,
                        "--child", arm, str(duration)], env=env, check=True, capture_output=True)
        text = out.read_text()
        names = re.search(r"^events: (.+)$", text, re.M).group(1).split()
        values = dict(zip(names, map(int, re.search(r"^summary: (.+)$", text, re.M).group(1).split())))
        return {what: sum(values[e] for e in events) for what, events in _EVENTS.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", nargs=2, metavar=("ARM", "SECONDS"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child[0], float(args.child[1]))
        return
    runs = {(arm, d): counts_of(arm, d) for arm in ("no sink", "recording") for d in (SHORT, LONG)}
    for (arm, d), c in runs.items():
        print(f"  {arm:10} {d:5.0f} s: " + ", ".join(f"{c[what] / 1e3:,.0f} k {what}" for what in _EVENTS))
    print(f"  {LONG - SHORT:.0f} simulated seconds:")
    for what in _EVENTS:
        per = {arm: runs[arm, LONG][what] - runs[arm, SHORT][what] for arm in ("no sink", "recording")}
        print(f"    {what:12} no sink {per['no sink'] / 1e3:,.0f} k, recording {per['recording'] / 1e3:,.0f} k:"
              f" recording adds {100 * (per['recording'] / per['no sink'] - 1):+.2f} %")
    fixed = runs["recording", SHORT]["instructions"] - runs["no sink", SHORT]["instructions"]
    print(f"  fixed (opening the log, starting the writer, closing): {fixed / 1e9:.3f} G instructions")


if __name__ == "__main__":
    main()
