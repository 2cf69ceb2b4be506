"""The Python codec's cost per frame: `python bench/bench_codec.py`.

Encodes and decodes one WRITE of 100 values (a ~215-byte frame, about the
size of a test-bed board's exchange) with sculptor.backends.teensy.protocol:
COBS, the frame check and the payload layout. Prints the median and spread
(min..max) of 7 repeats of 2,000 calls each, in microseconds per frame.
"""

from __future__ import annotations

import argparse
import statistics
import timeit

from sculptor.backends.teensy import protocol as p


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--calls", type=int, default=2000)
    args = parser.parse_args()
    message = p.Write(tuple(range(0, 4095, 41)))
    wire = p.encode(message, 7, 5)
    for name, call in (("encode", lambda: p.encode(message, 7, 5)), ("decode", lambda: p.Decoder().feed(wire))):
        runs = [timeit.timeit(call, number=args.calls) / args.calls * 1e6 for _ in range(args.repeats)]
        print(f"{name} {len(wire)}-byte frame: median {statistics.median(runs):.1f} us "
              f"({min(runs):.1f}..{max(runs):.1f})")


if __name__ == "__main__":
    main()
