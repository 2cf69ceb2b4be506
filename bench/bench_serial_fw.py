"""Full exchanges per second with the host-built firmware over a pty: `python bench/bench_serial_fw.py`.

One exchange = one WRITE carrying all outputs of a test-bed cluster board
(15 outputs: 3 LEDs, 6 SMA, 3 motors, 3 LED pairs) and its INPUTS reply
(3 light, 6 IR, 3 accelerometers = 18 words), encoded and decoded with the
Python codec (sculptor.backends.teensy.protocol), through pyserial, to the
firmware's protocol core (built with `make -C firmware host`, run with
--quiet). Boards run in parallel threads, one link each. Prints, per board
count, the median and spread (min..max over repeats) of exchanges per second
per board and the p50 / p99 round-trip time over all exchanges.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import serial

from sculptor.backends.teensy import protocol as p

ROOT = Path(__file__).resolve().parents[1]
OUTPUTS = [(0, p.KIND_LED), (1, p.KIND_LED), (2, p.KIND_LED), (3, p.KIND_MOTOR), (4, p.KIND_MOTOR), (5, p.KIND_MOTOR)]
OUTPUTS += [(8 + i, p.KIND_SMA) for i in range(6)] + [(14 + i, p.KIND_LED) for i in range(3)]
INPUTS = [(24 + i, p.KIND_ALS) for i in range(3)] + [(27 + i, p.KIND_IR) for i in range(6)]
INPUTS += [(36 + i, p.KIND_ACC) for i in range(3)]
CONFIG = p.Configure(ports=tuple(p.PortConfig(port, kind) for port, kind in OUTPUTS + INPUTS))


def start_board(binary: Path, name: str) -> tuple[subprocess.Popen, serial.Serial]:
    # its LEDs and motors free of SMA limits, as `sculptor layout write` would give it; wires cold
    proc = subprocess.Popen([str(binary), "--id", name, "--quiet", "--cold-wires", "--free-ports", "0-7,14-16"],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    pty = proc.stdout.readline().split("pty=", 1)[1].strip()
    # Keep reading its event lines (stalls...): a full pipe would block the firmware.
    threading.Thread(target=proc.stdout.read, daemon=True).start()
    return proc, serial.Serial(pty, timeout=0.5, exclusive=True)


SESSION = 0x5C0FFEE5


def exchange(port: serial.Serial, decoder: p.Decoder, message: p.Message, seq: int) -> p.Message:
    port.write(p.encode(message, seq, SESSION))
    while True:
        chunk = port.read(port.in_waiting or 1)
        if not chunk:
            raise RuntimeError(f"no reply to seq {seq}")
        for frame in decoder.feed(chunk):
            if frame.seq == seq:
                return frame.message


def run_board(port: serial.Serial, n: int, rtts: list[float], rates: list[float]) -> None:
    decoder = p.Decoder()
    identity = exchange(port, decoder, p.IdentifyRequest(), 0)
    exchange(port, decoder, dataclasses.replace(CONFIG, challenge=identity.challenge), 0)
    levels = [0] * len(OUTPUTS)
    start = time.perf_counter()
    for i in range(1, n + 1):
        levels[i % len(levels)] = (i * 37) % 4096
        t = time.perf_counter()
        reply = exchange(port, decoder, p.Write(tuple(levels)), i % 0xFFFF)
        rtts.append(time.perf_counter() - t)
        assert isinstance(reply, p.Inputs) and len(reply.words) == 18, reply
    rates.append(n / (time.perf_counter() - start))


def measure(binary: Path, boards: int, n: int, repeats: int) -> tuple[list[float], list[float]]:
    links = [start_board(binary, f"b{i}") for i in range(boards)]
    rates: list[float] = []
    rtts: list[float] = []
    try:
        for _ in range(repeats):
            per_run: list[float] = []
            threads = [threading.Thread(target=run_board, args=(port, n, rtts, per_run)) for _, port in links]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            rates.append(statistics.median(per_run))
    finally:
        for proc, port in links:
            port.close()
            proc.kill()
            proc.wait()
    return rates, rtts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exchanges", type=int, default=3000, help="exchanges per board per repeat")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--boards", type=int, nargs="+", default=[1, 4])
    args = ap.parse_args()
    build = subprocess.run(["make", "-s", "-C", str(ROOT / "firmware"), "host"], capture_output=True, text=True)
    if build.returncode != 0:
        sys.exit(f"bench_serial_fw: `make -C firmware host` failed:\n{build.stderr}")
    binary = ROOT / "firmware" / "build" / "host" / "sculptor-fw"
    for boards in args.boards:
        rates, rtts = measure(binary, boards, args.exchanges, args.repeats)
        q = statistics.quantiles(rtts, n=100)
        print(
            f"{boards} board(s): {statistics.median(rates):7.0f} exchanges/s per board "
            f"(min {min(rates):.0f} .. max {max(rates):.0f} over {args.repeats} repeats of {args.exchanges}); "
            f"round trip p50 {q[49] * 1e3:.3f} ms, p99 {q[98] * 1e3:.3f} ms"
        )


if __name__ == "__main__":
    main()
