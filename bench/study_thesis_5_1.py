"""Does the engine explore the bright, noisy part of thesis 5.1 *later*? The study, with the two real engines.

Runs the single Light node of thesis 5.1 for 2,500 ticks on 10 seeds, in the
configurations of examples/single_light.sculpt: its `thesis_2015` profile
(the Feb-2015 engine of the thesis' run: cumulative action value, children
at q = 0, its random cut search, the count-era thresholds), its
`thesis_2016` profile (the latest original: mean of the last 3 rewards,
Lasso, fixed epsilon 0.3), sculptor's own defaults (the example without a
profile) and random actions. Each runs
on `LightPlant` (sculptor.cbla.thesis_5_1) and, with --sim, on the simulated
sculpture (`sculptor simulate`'s physics). Per configuration it prints the
measures of `sculptor.cbla.thesis_5_1.Pattern` over the seeds; the thesis'
pattern is a late/early ratio above 1.3 (a later bright phase) after a dim
focus (a low bright share just after the first split). See docs/cbla.md,
"Behaviour: the single-node experiment".

    python bench/study_thesis_5_1.py [--seeds 10] [--sim]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from sculptor.backends.sim import SimBackend
from sculptor.cbla.thesis_5_1 import TICKS, Pattern, Trace, pattern, run_light
from sculptor.lang import compile_file
from sculptor.runtime import ListSink, simulate

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "single_light.sculpt"
#: name -> (profile of the example, parameters over it)
CONFIGURATIONS = {
    "2015 engine (thesis_2015)": ("thesis_2015", {}),
    "2016 engine (thesis_2016)": ("thesis_2016", {}),
    "sculptor defaults (no profile)": (None, {}),
    "random actions (thesis_2015, epsilon 1)": ("thesis_2015", {"exploration": "fixed", "epsilon": 1.0}),
}


def sim_trace(profile: str | None, params: dict, seed: int) -> Trace:
    """One run of the example in the simulator, its CBLA parameters overridden by ``params``."""
    graph = compile_file(str(EXAMPLE), profile=profile).graph
    graph.node("light").cbla.update(params)
    sink = ListSink()
    simulate(graph, SimBackend(), steps=TICKS, seed=seed, sink=sink)
    rec = sink.records
    return Trace(np.array([r.output for r in rec]), np.array([np.nan if r.error is None else r.error for r in rec]),
                 np.array([r.regions for r in rec]))


def row(name: str, patterns: list[Pattern]) -> str:
    ratio = np.array([p.late_over_early for p in patterns])
    after = np.array([p.after_split_bright for p in patterns])
    regions = [p.regions for p in patterns]
    return (f"| {name} | {min(regions)}-{max(regions)} | {np.nanmedian(after):.2f} "
            f"| {int((after <= 0.1).sum())} / {len(after)} "
            f"| {np.mean([p.bright_early for p in patterns]):.3f} | {np.mean([p.bright_late for p in patterns]):.3f} "
            f"| {int((ratio > 1.3).sum())} / {len(ratio)} "
            f"| {np.median(ratio):.2f} ({ratio.min():.2f}-{ratio.max():.2f}) "
            f"| {np.median([p.error_ratio for p in patterns]):.1f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--sim", action="store_true", help="also run each configuration in the simulator")
    args = parser.parse_args()
    print("| configuration, plant | regions | bright share, 200 ticks after the 1st split (median) "
          "| seeds dim first (that share <= 0.1) | bright 500-1000 | bright 1000-2500 | seeds late/early > 1.3 "
          "| late/early, median (range) | error falls (x, median) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, (profile, params) in CONFIGURATIONS.items():
        base = {**compile_file(str(EXAMPLE), profile=profile).graph.node("light").cbla, **params}
        print(row(f"{name}, LightPlant", [pattern(run_light(base, seed)) for seed in range(args.seeds)]))
        if args.sim:
            print(row(f"{name}, simulator", [pattern(sim_trace(profile, params, seed)) for seed in range(args.seeds)]))


if __name__ == "__main__":
    main()
