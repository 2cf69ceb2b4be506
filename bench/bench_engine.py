"""CBLA engine speed and memory per tick: `python bench/bench_engine.py`.

Times `CBLAEngine.tick` alone (the toy plant's step is outside the timed
span) for a Light-sized node (1 sensor, 1 action, 100 candidates), a
Half-Fin-sized node (3 sensors, 1 action) and the test bed's commonest shape,
a Reflex node with 4 sensors after links (`ReflexPlant`), each with its kind's
defaults (Lasso, alpha 0.02) and with least squares, and a Light-sized node with the generic
defaults (tau2 = 0 and a split lock of 1: it splits, merges and retries
splits far more often, the worst case), and the Light node of thesis 5.1
(least squares, no output cap: several regions, so all 100 candidates are
scored every tick; the capped Light cases mostly keep one region, where a
tick draws a single candidate), over 2,000 and 100,000 ticks. Prints the
median and spread (10th-90th and 25th-75th percentiles, max) of the
microseconds per tick, then the peak memory a run of each length allocates
(tracemalloc, in separate runs because tracing slows numpy) and the
engine's state size at the end of the run.

`--testbed` instead replays the real test bed: it simulates
examples/testbed.sculpt for 900 s once, recording every CBLA engine's
parameters and the sensor vectors of its ticks, then replays those ticks on
fresh engines (the same actions follow, since the engine is deterministic)
and prints the engines' CPU time per tick, best and median of `--repeat`
replays, with a digest of every TickResult (so a faster engine can be shown
to decide exactly the same).
"""

from __future__ import annotations

import argparse
import gc
import hashlib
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
    # thesis 5.1's run: no output cap, so the node splits into 4-6 regions and scores all 100 candidates
    "light 5.1 (linear)": (LightPlant, {**DEFAULTS_BY_KIND["light"], "model": "linear", "activation": "none"}),
    "half_fin (lasso)": (ChangingFinPlant, {**DEFAULTS_BY_KIND["half_fin"]}),
    "half_fin (linear)": (ChangingFinPlant, {**DEFAULTS_BY_KIND["half_fin"], "model": "linear"}),
    "reflex 4 (lasso)": (ReflexPlant, {**DEFAULTS_BY_KIND["reflex"]}),
}


def _plant(cls, seed: int):
    return cls(seed=seed, change_at=10**12) if cls is ChangingFinPlant else cls(seed=seed)


def _setup(cls, params: dict, seed: int):
    """A seeded toy plant and a fresh engine of its size."""
    plant = _plant(cls, seed)
    return plant, CBLAEngine(n_sensors=plant.n_sensors, n_actions=1, seed=seed, **params)


def time_ticks(cls, params: dict, n: int, seed: int = 0) -> tuple[np.ndarray, CBLAEngine]:
    """Nanoseconds of each of n ticks, and the engine afterwards."""
    plant, engine = _setup(cls, params, seed)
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
    """Peak bytes traced while building an engine and running n ticks (untimed: no per-tick array)."""
    tracemalloc.start()
    plant, engine = _setup(cls, params, 0)
    s = plant.initial()
    for _ in range(n):
        s = plant.step(engine.tick(s).action)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak


def record_testbed(duration: float = 900.0, seed: int = 1) -> list[tuple]:
    """("new", k, params) and ("tick"/"resume", k, sensors) of every engine call of a test-bed run."""
    from sculptor.backends.sim import SimBackend
    from sculptor.lang import compile_file
    from sculptor.runtime.simulate import simulate

    graph = compile_file("examples/testbed.sculpt").graph
    log: list[tuple] = []
    ids: dict[int, int] = {}
    tick, resume = CBLAEngine.tick, CBLAEngine.resume

    def key(engine) -> int:
        if id(engine) not in ids:
            ids[id(engine)] = len(ids)
            log.append(("new", ids[id(engine)], engine.get_params()))
        return ids[id(engine)]

    def rec_tick(self, s):
        log.append(("tick", key(self), np.array(s, dtype=float)))
        return tick(self, s)

    def rec_resume(self, s):
        log.append(("resume", key(self), np.array(s, dtype=float)))
        return resume(self, s)

    CBLAEngine.tick, CBLAEngine.resume = rec_tick, rec_resume
    try:
        simulate(graph, SimBackend(), duration=duration, seed=seed)
    finally:
        CBLAEngine.tick, CBLAEngine.resume = tick, resume
    return log


def replay(log: list[tuple], digest: bool = False) -> tuple[float, int, str]:
    """CPU seconds of all the recorded engine calls on fresh engines, their count, and a digest."""
    engines = {k: CBLAEngine(**params) for kind, k, params in log if kind == "new"}
    calls = [(getattr(engines[k], kind), s) for kind, k, s in log if kind != "new"]
    h = hashlib.sha256()
    gc.collect()
    gc.disable()
    try:
        clock = time.process_time
        t0 = clock()
        results = [f(s) for f, s in calls]
        spent = clock() - t0
    finally:
        gc.enable()
    if digest:
        for r in results:
            h.update(repr((r.action.tolist(), r.prediction.tolist(), r.error, r.region, r.regions,
                           r.action_value, r.best_action.tolist(), r.epsilon, r.explored,
                           r.relative_action_value, r.m_max, r.idle)).encode())
    return spent, len(calls), h.hexdigest()[:16]


def main_testbed(repeat: int) -> None:
    log = record_testbed()
    _, n, digest = replay(log, digest=True)
    times = sorted(replay(log)[0] for _ in range(repeat))
    best, median = times[0], times[len(times) // 2]
    print(f"test bed replay: {n} engine calls, {sum(1 for e in log if e[0] == 'new')} engines; "
          f"CPU {best:.3f} s best, {median:.3f} s median of {repeat}: "
          f"{best / n * 1e6:.2f} us/tick best, {median / n * 1e6:.2f} median; results digest {digest}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, nargs="+", default=[2000, 100_000])
    ap.add_argument("--testbed", action="store_true", help="replay the 900 s test-bed run's engine ticks")
    ap.add_argument("--repeat", type=int, default=5, help="replays with --testbed")
    args = ap.parse_args()
    if args.testbed:
        main_testbed(args.repeat)
        return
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
        peaks = ", ".join(f"{n:,} ticks {peak_bytes(cls, params, n) / 1024:.0f} KiB" for n in args.ticks)
        print(f"peak traced memory, {name}: {peaks}", flush=True)
    print(f"process max RSS: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
