"""`sculptor analyze` on a 24-hour, 60-node log: `python bench/bench_analyze.py [--file PATH]`.

Writes (once; reused when ``--file`` exists) a log of 60 nodes ticking every
0.925 s for 24 h, about 5.6 million tick rows, through the real Recorder.
Then times the analysis of the whole day in 1 s bins (eq. 5.1-5.4) and of
a 30 s trigger window with sample metrics, in this process, and the whole
`sculptor analyze FILE` command as a user runs it; prints medians and
spreads (the command's CPU is its own process's, not counted here).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sculptor.analysis.activation import analyze
from sculptor.analysis.ratings import Sample
from sculptor.record import LogReader, Recorder, SessionInfo
from sculptor.contracts.ticks import TickRecord

NODES = [f"c{c}.{kind}{j}" for c in range(1, 5) for j in range(3) for kind in ("light", "hfl", "hfr", "rxm", "rxl")]
PERIOD = 0.925
DAY = 24 * 3600.0


def write_day(path: Path) -> int:
    """Record one synthetic day; returns the number of tick rows."""
    rng = np.random.default_rng(5)
    steps = int(DAY / PERIOD)
    levels = rng.random((steps, len(NODES))).tolist()
    with Recorder.create(path, SessionInfo(source="bench", seed=5, backend="sim")) as rec:
        for k in range(steps):
            t = k * PERIOD
            row = levels[k]
            for j, node in enumerate(NODES):
                level = row[j]
                rec.tick(TickRecord(t + j * 1e-3, node, "cbla", [level, 0.5], level, [level, 0.5], 0.01, j % 3, 3,
                                    0.001, level, 0.3, False, 1.0, 1.0, False))
            if k % 20000 == 0:
                rec.event(t, "trigger", None, {})
    return steps * len(NODES)


def timed(fn, repeat: int) -> tuple[list[float], list[float]]:
    """Wall and CPU seconds of each repeat."""
    wall, cpu = [], []
    for _ in range(repeat):
        start, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - c)
    return wall, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--file", type=Path, help="log to reuse or create (default: a temporary file)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = args.file or Path(tmp) / "day.sqlite"
        if not path.exists():
            start = time.perf_counter()
            n = write_day(path)
            print(f"wrote {n} tick rows in {time.perf_counter() - start:.1f} s ({path.stat().st_size / 1e6:.0f} MB)")
        with LogReader(path, integrity=False) as log:
            (rows,), = log.query("SELECT count(*) FROM ticks")
        print(f"{rows} tick rows, 60 nodes, 24 h")
        cases = {
            "whole day, 1 s bins": lambda: analyze(path, width=1.0),
            "30 s trigger window + 8 samples": lambda: analyze(
                path, start=43200.0, end=43230.0, samples=[Sample(43200.0 + 150 * i) for i in range(8)]),
            # what a user waits for: the command, interpreter start and integrity check included
            "`sculptor analyze FILE` (whole day, the command)": lambda: subprocess.run(
                [sys.executable, "-c", "from sculptor.cli import main; main()", "analyze", str(path)],
                check=True, stdout=subprocess.DEVNULL),
        }
        for name, fn in cases.items():
            wall, cpu = timed(fn, args.repeat)
            print(f"  {name}: wall median {statistics.median(wall):.2f} s (min {min(wall):.2f}, max {max(wall):.2f});"
                  f" CPU median {statistics.median(cpu):.2f} s (min {min(cpu):.2f}, max {max(cpu):.2f})")


if __name__ == "__main__":
    main()
