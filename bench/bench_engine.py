"""CBLA engine speed and memory per tick: `python bench/bench_engine.py`.

Times `CBLAEngine.tick` alone (the toy plant's step is outside the timed
span) for a Light-sized node (1 sensor, 1 action, 100 candidates), a
Half-Fin-sized node (3 sensors, 1 action) and the test bed's commonest shape,
a Reflex node with 4 sensors after links (`ReflexPlant`), each with its kind's
defaults (Lasso, alpha 0.02) and with least squares, and a Light-sized node with the generic
defaults (tau2 = 0 and a split lock of 1: it splits, merges and retries
splits far more often, the worst case), over 2,000 and 100,000 ticks. Prints the
median and spread (10th-90th and 25th-75th percentiles, max) of the
microseconds per tick, then the peak memory a 2,000-tick run allocates
(tracemalloc, in a separate run because tracing slows numpy) and the
engine's state size at the end of the long run.
"""

from __future__ import annotations

import argparse
import resource
import time
import tracemalloc

import numpy as np

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.toy_plants import ChangingFinPlant, LightPlant, ReflexPlant

CASES = {
    "light (lasso)": (LightPlant, {**DEFAULTS_BY_KIND["light"]}),
    "light (linear)": (LightPlant, {**DEFAULTS_BY_KIND["light"], "model": "linear"}),
    "light (generic)": (LightPlant, {**DEFAULTS_BY_KIND["generic"]}),
    "half_fin (lasso)": (ChangingFinPlant, {**DEFAULTS_BY_KIND["half_fin"]}),
    "half_fin (linear)": (ChangingFinPlant, {**DEFAULTS_BY_KIND["half_fin"], "model": "linear"}),
    "reflex 4 (lasso)": (ReflexPlant, {**DEFAULTS_BY_KIND["reflex"]}),
}


def _plant(cls, seed: int):
    return cls(seed=seed, change_at=10**12) if cls is ChangingFinPlant else cls(seed=seed)


def time_ticks(cls, params: dict, n: int, seed: int = 0) -> tuple[np.ndarray, CBLAEngine]:
    """Nanoseconds of each of n ticks, and the engine afterwards."""
    plant = _plant(cls, seed)
    engine = CBLAEngine(n_sensors=plant.n_sensors, n_actions=1, seed=seed, **params)
    s = plant.initial()
    out = np.empty(n)
    clock = time.perf_counter_ns
    for i in range(n):
        t0 = clock()
        r = engine.tick(s)
        out[i] = clock() - t0
        s = plant.step(r.action)
    return out, engine


def peak_bytes(cls, params: dict, n: int = 2000) -> int:
    """Peak bytes traced while building an engine and running n ticks."""
    tracemalloc.start()
    time_ticks(cls, params, n)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, nargs="+", default=[2000, 100_000])
    args = ap.parse_args()
    print(f"{'case':20} {'ticks':>7} {'median':>7} {'p25-p75':>13} {'p10-p90':>13} {'max':>8}  us/tick; "
          "state KiB, regions at the end")
    for name, (cls, params) in CASES.items():
        for n in args.ticks:
            ns, engine = time_ticks(cls, params, n)
            us = ns / 1000.0
            p10, p25, p50, p75, p90 = np.percentile(us, [10, 25, 50, 75, 90])
            state = sum(a.nbytes for a in engine.get_state()[1].values()) / 1024
            print(f"{name:20} {n:7d} {p50:7.1f} {p25:6.1f}-{p75:6.1f} {p10:6.1f}-{p90:6.1f} {us.max():8.0f}"
                  f"  {state:7.1f} KiB, {len(engine.regions())} regions", flush=True)
    for name, (cls, params) in CASES.items():
        print(f"peak traced memory, 2,000 ticks, {name}: {peak_bytes(cls, params) / 1024:.0f} KiB")
    print(f"process max RSS: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
