"""Recording overhead on the tick loop: `python bench/bench_record.py`.

The 900 s simulation of examples/testbed.sculpt (60 nodes, 58,320 node
ticks), the benchmark of bench_simulate.py, run four ways in every repeat
(the order rotating from repeat to repeat):

- **no sink**: as bench_simulate.py and ``--no-log`` run it, nothing is packed;
- **blocks dropped**: every group tick packed into a TickBlock, then dropped;
- **recording**: every tick recorded through the Recorder, close included
  (until the last row is committed);
- **recording + snapshots**: what ``sculptor simulate --log`` does, with every
  engine's state saved every 120 s and at the end;
- **writer discarding** (with ``--arms``, a diagnosis): recording as above, but
  the writer process replaced by ``cat > /dev/null``, which costs next to no
  CPU: what the simulating side pays, without the writer running beside it;
- **busy neighbour** (with ``--arms``, a diagnosis): no sink, but a Python
  busy loop runs in another process for the whole run: how much any
  CPU-bound process beside the run slows it. Near 0 % when the machine's
  CPUs are separate cores; where they are hyperthreads of one core, the
  writer's CPU time is paid at that rate by the simulation it runs beside.

This 2-vCPU virtual machine is shared: the same run's wall time moves by
10-30 % from minute to minute. So each repeat's arms run back to back and
the overhead is given as the median, over repeats, of each repeat's ratio to
its own "no sink" run, with the quartiles of those ratios; beside it the
geometric mean of the ratios with a 95 % bootstrap confidence interval
(10,000 resamples of the repeats, seeded) and the ratio of the arms'
medians. Also: the simulating process's CPU time, the writer process's, and
the machine's steal time during the run (the time the hypervisor ran
something else while this VM's CPUs wanted to run, summed over its CPUs,
from /proc/stat): on this VM it grows whenever the writer keeps the second
CPU busy, and that time is taken from the simulation too.

``--save FILE`` appends every repeat's figures to FILE (one JSON object per
line); ``--pool FILE ...`` prints the same summary over the repeats saved by
several runs, without running anything: the estimate of a longer spell
than one run, with one interval over all its repeats.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path

from sculptor.backends.sim import SimBackend
from sculptor.record import Recorder, SessionInfo
from sculptor.contracts.blocks import TickBlock

ARMS = ("no sink", "blocks dropped", "recording", "recording + snapshots", "writer discarding", "busy neighbour")
DEFAULT_ARMS = ARMS[:4]
TESTBED = Path(__file__).resolve().parents[1] / "examples" / "testbed.sculpt"


class DropBlocks:
    """What a run with a sink pays before the recorder: the blocks are packed, then dropped."""

    def ticks(self, block: TickBlock) -> None:
        pass

    def event(self, event) -> None:
        pass

    def close(self) -> None:
        pass


@dataclass(frozen=True)
class Run:
    """One test-bed run's seconds."""

    wall: float
    cpu: float  # the simulating process's
    writer_cpu: float  # its child processes' (the writer's)
    steal: float  # the machine's, over all its CPUs (NaN where /proc/stat has none)


def steal_seconds() -> float:
    """The machine's steal time so far, summed over its CPUs (Linux; NaN elsewhere)."""
    try:
        with open("/proc/stat") as stat:
            fields = stat.readline().split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return math.nan


def testbed(arm: str, graph, path: Path) -> Run:
    """The seconds of the 900 s test-bed simulation run as ``arm``."""
    from sculptor.runtime.simulate import simulate

    sink, snapshot, neighbour = None, None, None
    if arm == "busy neighbour":
        neighbour = subprocess.Popen([sys.executable, "-c", "while True: pass"])
        time.sleep(0.2)  # running, not starting up
    elif arm == "blocks dropped":
        sink = DropBlocks()
    elif arm == "writer discarding":
        sink = discarding_recorder(path, graph)
    elif arm.startswith("recording"):
        sink = Recorder.create(path, SessionInfo(graph=graph, seed=0, backend="sim"))
        if arm.endswith("snapshots"):
            snapshot = sink.snapshot_round  # (t, states): the runtime's snapshot handler
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    steal, start, cpu = steal_seconds(), time.perf_counter(), time.process_time()
    summary = simulate(graph, SimBackend(), duration=900.0, seed=0, sink=sink, snapshot=snapshot)
    wall, cpu, steal = time.perf_counter() - start, time.process_time() - cpu, steal_seconds() - steal
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if neighbour is not None:
        neighbour.kill()
        neighbour.wait()
    assert summary.node_ticks == 58_320, summary.node_ticks
    return Run(wall, cpu, after.ru_utime + after.ru_stime - children.ru_utime - children.ru_stime, steal)


def discarding_recorder(path: Path, graph) -> Recorder:
    """A Recorder whose writer process is ``cat > /dev/null``: every frame is sent, none is written."""
    from sculptor.record import recorder

    popen = recorder.subprocess.Popen
    recorder.subprocess.Popen = lambda cmd, **kw: popen(["sh", "-c", "cat > /dev/null"], **kw)
    try:
        return Recorder.create(path, SessionInfo(graph=graph, seed=0, backend="sim"))
    finally:
        recorder.subprocess.Popen = popen


def pack_cost(graph) -> float:
    """Seconds spent in TickBlock.pack during one test-bed run (the runtime's share of recording)."""
    from sculptor.runtime import nodes
    from sculptor.runtime.simulate import simulate

    spent = [0.0]

    class TimedBlock(TickBlock):
        @classmethod
        def pack(cls, *args):
            start = time.perf_counter()
            block = TickBlock.pack(*args)
            spent[0] += time.perf_counter() - start
            return block

    nodes.TickBlock = TimedBlock
    try:
        simulate(graph, SimBackend(), duration=900.0, seed=0, sink=DropBlocks())
    finally:
        nodes.TickBlock = TickBlock
    return spent[0]


def _quartiles(values: list[float]) -> tuple[float, float]:
    q = statistics.quantiles(values, n=4) if len(values) > 1 else values * 3
    return q[0], q[2]


def geometric_mean_ci(ratios: list[float], resamples: int = 10_000) -> tuple[float, float, float]:
    """The geometric mean of wall-time ratios, in per cent over 1, and its 95 % bootstrap interval."""
    logs = [math.log(r) for r in ratios]
    rng = random.Random(0)
    means = sorted(statistics.fmean(rng.choices(logs, k=len(logs))) for _ in range(resamples))
    low, mean, high = means[int(0.025 * resamples)], statistics.fmean(logs), means[int(0.975 * resamples)]
    return tuple(100 * (math.exp(x) - 1) for x in (mean, low, high))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--arms", default=",".join(DEFAULT_ARMS),
                    help=f"comma-separated arms to run, of: {', '.join(ARMS)} (\"no sink\" always runs)")
    ap.add_argument("--no-pack", action="store_true", help="skip timing TickBlock.pack")
    ap.add_argument("--save", type=Path, metavar="FILE", help="append every repeat's figures to FILE (JSON lines)")
    ap.add_argument("--pool", type=Path, nargs="+", metavar="FILE",
                    help="summarise the repeats saved in these files instead of running")
    args = ap.parse_args()
    if args.pool:
        try:
            repeats = load_repeats(args.pool)
        except (OSError, ValueError) as exc:
            ap.error(f"--pool: cannot read the saved repeats: {exc}")
        report(repeats, f"saved in {', '.join(map(str, args.pool))}")
        return
    chosen = [a.strip() for a in args.arms.split(",")]
    unknown = [a for a in chosen if a not in ARMS]
    if unknown:
        ap.error(f"unknown arm(s) {', '.join(unknown)}; the arms are: {', '.join(ARMS)}")
    arms = ("no sink", *(a for a in ARMS[1:] if a in chosen))
    from sculptor.lang import compile_file

    graph = compile_file(TESTBED).graph
    print(f"load average at start: {os.getloadavg()[0]:.2f}")
    repeats: list[dict[str, Run]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            repeat: dict[str, Run] = {}
            for arm in arms[k % len(arms):] + arms[:k % len(arms)]:
                repeat[arm] = testbed(arm, graph, Path(tmp) / f"tb{k}.sqlite")
                (Path(tmp) / f"tb{k}.sqlite").unlink(missing_ok=True)
            repeats.append(repeat)
            if args.save:
                save_repeat(args.save, repeat)
    report(repeats)
    if not args.no_pack:
        packs = [pack_cost(graph) for _ in range(3)]
        print(f"  TickBlock.pack: {statistics.median(packs):.3f} s per run (min {min(packs):.3f}),"
              f" {statistics.median(packs) / 58_320 * 1e6:.2f} us per node tick")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


def save_repeat(path: Path, repeat: dict[str, Run]) -> None:
    """Append one repeat's runs to ``path`` as a JSON line, with the time it ended (UTC)."""
    line = {"utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "runs": {arm: asdict(run) for arm, run in repeat.items()}}
    with path.open("a") as out:
        out.write(json.dumps(line) + "\n")


def load_repeats(paths: list[Path]) -> list[dict[str, Run]]:
    """The repeats saved in ``paths``, keeping the arms that every one of them ran."""
    repeats = []
    for path in paths:
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if line.strip():
                try:
                    repeats.append({arm: Run(**run) for arm, run in json.loads(line)["runs"].items()})
                except (ValueError, KeyError, TypeError, AttributeError):
                    raise ValueError(f"{path}, line {number}, is not a repeat written by --save") from None
    if not repeats:
        raise ValueError("no repeats in them")
    common = set.intersection(*(set(r) for r in repeats))
    return [{arm: r[arm] for arm in ARMS if arm in common} for r in repeats]


def report(repeats: list[dict[str, Run]], source: str = "") -> None:
    """Each arm's medians, and every arm's overhead over its repeats' own "no sink" runs."""
    arms = [arm for arm in ARMS if arm in repeats[0]]
    runs = {arm: [r[arm] for r in repeats] for arm in arms}
    base = runs["no sink"]
    print(f"examples/testbed.sculpt, 900 s simulated, 58,320 node ticks, {len(repeats)} repeats"
          + (f" {source}" if source else ""))
    for arm, rows in runs.items():
        walls = [r.wall for r in rows]
        line = (f"  {arm:22} wall median {statistics.median(walls):.3f} s (min {min(walls):.3f}, max {max(walls):.3f})"
                f"  CPU median {statistics.median(r.cpu for r in rows):.3f} s")
        if arm not in ("no sink", "blocks dropped", "busy neighbour"):  # the arms with a writer process
            line += f"  writer CPU median {statistics.median(r.writer_cpu for r in rows):.3f} s"
        print(line + f"  steal median {statistics.median(r.steal for r in rows):.3f} s")
    for arm in arms[1:]:
        ratios = [r.wall / b.wall for r, b in zip(runs[arm], base)]
        lo, hi = _quartiles([100 * (r - 1) for r in ratios])
        mean, ci_lo, ci_hi = geometric_mean_ci(ratios)
        medians = 100 * (statistics.median(r.wall for r in runs[arm]) / statistics.median(b.wall for b in base) - 1)
        print(f"  {arm} over no sink: {100 * (statistics.median(ratios) - 1):+.1f} % median of the repeats' ratios"
              f" (quartiles {lo:+.1f} to {hi:+.1f} %); geometric mean {mean:+.1f} % (95 % CI {ci_lo:+.1f} to"
              f" {ci_hi:+.1f} %); ratio of medians {medians:+.1f} %")


if __name__ == "__main__":
    main()
