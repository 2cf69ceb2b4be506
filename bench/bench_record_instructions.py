"""Recording's cost to the simulating process in instructions: `python bench/bench_record_instructions.py`.

Wall time on this shared machine moves by 10-30 % from minute to minute
(bench_record.py), more than the margin it is meant to show. Instructions
do not: this runs the test-bed simulation under valgrind's callgrind (the
writer process runs natively beside it, unmeasured), without a sink and
recording every tick, each for 30 s and for 330 s of run time. The
difference between the two lengths cancels start-up, compiling and the
recorder's opening, leaving what 300 simulated seconds cost each way.
Takes ~5 minutes; needs valgrind (Debian package valgrind).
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
    from sculptor.lang import compile_file
    from sculptor.record import Recorder, SessionInfo
    from sculptor.runtime.simulate import simulate

    graph = compile_file(TESTBED).graph
    with tempfile.TemporaryDirectory() as tmp:
        sink = None
        if arm == "recording":
            sink = Recorder.create(Path(tmp) / "run.sqlite", SessionInfo(graph=graph, seed=0, backend="sim"))
        simulate(graph, duration=duration, seed=0, sink=sink)


def instructions(arm: str, duration: float) -> int:
    """Instructions the simulating process executed (all its threads), as callgrind counts them."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        env = {**os.environ, "PYTHONHASHSEED": "0", "OPENBLAS_NUM_THREADS": "1"}
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable, __file__,
                        "--child", arm, str(duration)], env=env, check=True, capture_output=True)
        return int(re.search(r"^summary: (\d+)", out.read_text(), re.M).group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", nargs=2, metavar=("ARM", "SECONDS"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child[0], float(args.child[1]))
        return
    counts = {(arm, d): instructions(arm, d) for arm in ("no sink", "recording") for d in (SHORT, LONG)}
    per = {arm: counts[arm, LONG] - counts[arm, SHORT] for arm in ("no sink", "recording")}
    for (arm, d), n in counts.items():
        print(f"  {arm:10} {d:5.0f} s: {n / 1e9:.3f} G instructions")
    print(f"  {LONG - SHORT:.0f} simulated seconds: no sink {per['no sink'] / 1e9:.3f} G, recording"
          f" {per['recording'] / 1e9:.3f} G: recording adds {100 * (per['recording'] / per['no sink'] - 1):+.2f} %")
    print(f"  fixed (opening the log, starting the writer, closing): "
          f"{(counts['recording', SHORT] - counts['no sink', SHORT]) / 1e9:.3f} G")


if __name__ == "__main__":
    main()
