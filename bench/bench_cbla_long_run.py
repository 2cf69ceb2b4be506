"""A month-long node in one run: `python bench/bench_cbla_long_run.py`.

1,000,000 ticks of a Half-Fin-sized node (3 sensors, 1 action, Half-Fin
defaults) on `ChangingFinPlant`, whose response changes completely halfway.
Every 100,000 ticks prints the leaf regions, splits and merges so far, the
engine's state size, the process's resident memory and the mean prediction
error of the last 2,000 ticks; at the end, the error before the change,
just after it and at the end (re-learning), and the median and spread of the
microseconds per tick.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.toy_plants import ChangingFinPlant


def rss_mib() -> float:
    """Current resident set size of this process (Linux)."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * 4096 / 2**20


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=1_000_000)
    ap.add_argument("--max-regions", type=int, default=DEFAULTS_BY_KIND["half_fin"]["max_regions"])
    args = ap.parse_args()
    n = args.ticks
    plant = ChangingFinPlant(seed=0, change_at=n // 2)
    engine = CBLAEngine(n_sensors=3, n_actions=1, seed=0,
                        **{**DEFAULTS_BY_KIND["half_fin"], "max_regions": args.max_regions})
    s = plant.initial()
    errors = np.full(n, np.nan)
    per_tick = np.full(n, 0.0)  # touched now, so the RSS column shows only the engine's growth
    clock = time.perf_counter_ns
    every = max(n // 10, 1)
    print(f"{'tick':>8} {'regions':>7} {'splits':>6} {'merges':>6} {'state KiB':>9} {'RSS MiB':>7} {'error':>7}")
    for t in range(n):
        t0 = clock()
        r = engine.tick(s)
        per_tick[t] = clock() - t0
        s = plant.step(r.action)
        if r.error is not None:
            errors[t] = r.error
        if t % every == every - 1:
            state = sum(a.nbytes for a in engine.get_state()[1].values()) / 1024
            print(f"{t + 1:8d} {r.regions:7d} {engine.splits_:6d} {engine.merges_:6d} {state:9.1f} "
                  f"{rss_mib():7.1f} {np.nanmean(errors[t - 1999:t + 1]):7.4f}", flush=True)
    h = n // 2
    before = np.nanmean(errors[h - 2000:h])
    print(f"mean error: 2,000 ticks before the change {before:.4f}; 300 after {np.nanmean(errors[h:h + 300]):.4f}; "
          f"2,000 after {np.nanmean(errors[h:h + 2000]):.4f}; last 2,000 {np.nanmean(errors[-2000:]):.4f}")
    us = per_tick / 1000
    p10, p50, p90 = np.percentile(us, [10, 50, 90])
    print(f"us per tick: median {p50:.1f}, p10-p90 {p10:.1f}-{p90:.1f}, max {us.max():.0f}; "
          f"total {us.sum() / 1e6:.1f} s")


if __name__ == "__main__":
    main()
