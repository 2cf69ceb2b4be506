"""Full exchanges per board through the host backend: `python bench/bench_serial.py`.

Measures the path a hardware run takes: `TeensyBackend.exchange` (levels to
12-bit values, WRITE, INPUTS reply matched by sequence number, words to
counts and g) over pyserial to the host-built firmware on a pty (built into
a temporary directory with `make -C firmware host`, run with --quiet). Each
board carries one cluster of examples/testbed.sculpt: 15 outputs and 18
input words.

Two ways of driving N boards:
- ``sequential``: the runtime's I/O cycle, one exchange per board in turn
  (exchanges/s per board = cycles/s);
- ``threads``: one thread per board exchanging as fast as it can (the
  capacity of each link when boards are served concurrently).

Prints, per mode and board count, the median and spread (min..max over the
repeats) of fresh exchanges (a reply came back) per second per board and
the p50 / p99 round-trip time of those exchanges, then the replies missed.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from sculptor.backends.teensy.backend import TeensyBackend
from sculptor.backends.teensy.session import LinkOptions
from sculptor.lang import compile_file

ROOT = Path(__file__).resolve().parents[1]


def build(directory: Path) -> Path:
    subprocess.run(["make", "-s", "-C", str(ROOT / "firmware"), "host", f"BUILD={directory}"], check=True)
    return directory / "host" / "sculptor-fw"


def free_ports(board) -> str:
    """The ports a test-bed cluster board's layout frees (its LEDs and motors), as `sculptor layout write` would."""
    from sculptor.backends.teensy.layout import board_layouts
    from sculptor.backends.teensy.tools import layout_for

    graph = compile_file(str(ROOT / "examples" / "testbed.sculpt")).graph
    mask = layout_for(board_layouts(graph)[graph.boards[board].name]).free_mask
    return ",".join(str(port) for port in range(24) if mask >> port & 1)


def start_boards(binary: Path, n: int) -> tuple[list[subprocess.Popen], list[str]]:
    """``n`` boards laid out as the test bed's clusters, their wires cold (no hold after this start)."""
    procs, ptys = [], []
    for i in range(n):
        proc = subprocess.Popen([str(binary), "--id", f"bench{i}", "--quiet", "--cold-wires", "--free-ports",
                                 free_ports(i)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        procs.append(proc)
        ptys.append(proc.stdout.readline().split("pty=", 1)[1].strip())
        # keep draining its event lines (loop stalls ...): a full pipe would block the firmware
        threading.Thread(target=proc.stdout.read, daemon=True).start()
    return procs, ptys


def testbed_on(ptys: list[str]):
    """The test bed's first len(ptys) clusters, each board moved to a pty."""
    graph = compile_file(str(ROOT / "examples" / "testbed.sculpt")).graph
    boards = tuple(dataclasses.replace(b, serial=None, port=pty) for b, pty in zip(graph.boards, ptys))
    kept = {b.name for b in boards}
    devices = tuple(d for d in graph.devices if d.board in kept)
    channels = {c for d in devices for c in d.channels}
    return dataclasses.replace(graph, boards=boards, devices=devices,
                               channels=tuple(c for c in graph.channels if c.name in channels), nodes=(), drivers=())


def outputs_of(backend: TeensyBackend, board: str, k: int) -> dict[str, float]:
    channels = backend._boards[board].wiring.outputs
    return {c: ((k + i) * 37 % 101) / 100 for i, c in enumerate(channels)}


def timed(backend: TeensyBackend, board: str, k: int, rtts: list[float]) -> int:
    """One exchange; its round trip is kept only when a fresh reply came back (1), not when stale (0)."""
    t = time.perf_counter()
    reading = backend.exchange(board, outputs_of(backend, board, k), 0.0)
    if reading.stale:
        return 0
    rtts.append(time.perf_counter() - t)
    return 1


def sequential(backend: TeensyBackend, boards: list[str], seconds: float) -> tuple[float, list[float]]:
    rtts: list[float] = []
    fresh, k = 0, 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        fresh += sum(timed(backend, b, k, rtts) for b in boards)
        k += 1
    return fresh / len(boards) / (time.perf_counter() - start), rtts


def threaded(backend: TeensyBackend, boards: list[str], seconds: float) -> tuple[float, list[float]]:
    results: dict[str, tuple[int, list[float]]] = {}

    def drive(b: str) -> None:
        rtts: list[float] = []
        fresh, k = 0, 0
        start = time.perf_counter()
        while time.perf_counter() - start < seconds:
            fresh += timed(backend, b, k, rtts)
            k += 1
        results[b] = (fresh, rtts)

    threads = [threading.Thread(target=drive, args=(b,)) for b in boards]
    start = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    wall = time.perf_counter() - start
    rate = statistics.mean(k for k, _ in results.values()) / wall
    return rate, [r for _, rtts in results.values() for r in rtts]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--boards", type=int, nargs="+", default=[1, 4])
    parser.add_argument("--seconds", type=float, default=2.0, help="per repeat")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        binary = build(Path(tmp))
        print(f"{'mode':<11}{'boards':>7}{'exch/s/board median':>21}{'min..max':>17}{'rtt p50':>10}{'rtt p99':>10}")
        for n in args.boards:
            procs, ptys = start_boards(binary, n)
            backend = TeensyBackend(LinkOptions(reply_timeout=0.2))  # a loaded machine must not drop links
            try:
                backend.start(testbed_on(ptys), seed=0)
                names = list(backend.boards)
                for mode, fn in (("sequential", sequential), ("threads", threaded)):
                    rates, rtts = [], []
                    for _ in range(args.repeats):
                        rate, r = fn(backend, names, args.seconds)
                        rates.append(rate)
                        rtts += r
                    p50, p99 = np.percentile(rtts, [50, 99]) * 1000
                    print(f"{mode:<11}{n:>7}{statistics.median(rates):>21,.0f}"
                          f"{f'{min(rates):,.0f}..{max(rates):,.0f}':>17}{p50:>8.3f}ms{p99:>8.3f}ms")
                misses = sum(h.misses for h in backend.health().values())
                print(f"{'':<11}{'':>7}  missed replies over all repeats: {misses}")
            finally:
                backend.close()
                for proc in procs:
                    proc.stdin.write("quit\n")
                    proc.stdin.flush()
                    proc.wait(timeout=5)


if __name__ == "__main__":
    main()
