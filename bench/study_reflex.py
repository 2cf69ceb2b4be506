"""Does a reflex make CBLA as responsive as the rules without losing its variety? A reproducible study.

Runs the 60-node test bed (spatial links, high sensitivity, as the thesis'
user study) through the user-study scenario (a visitor wandering along it for
600 s, its engine switch left out) once per engine and seed, records each run
and prints what `sculptor analyze` reports of it: the response latency from a
cone entry to the first output change (median, p95, answered entries) and the
variety (action entropy per 10 s window, repetition rate), then per engine the
median and range over seeds, and the two goals of docs/cbla.md "Reflex".

    python bench/study_reflex.py [--seeds 3] [--duration 600]
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
from pathlib import Path

import numpy as np

from sculptor.analysis.activation import analyze
from sculptor.backends.sim import SimBackend
from sculptor.backends.sim.scenario_file import load_scenario
from sculptor.lang import compile_file
from sculptor.record import Recorder, SessionInfo
from sculptor.runtime import simulate

ROOT = Path(__file__).resolve().parents[1]
ENGINES = ("prescribed", "cbla", "hybrid")


def run(engine: str, seed: int, duration: float, folder: Path) -> tuple[float, float, int, int, float, float]:
    """(median, p95 latency, answered, entries, entropy, repetition) of one recorded run."""
    graph = compile_file(str(ROOT / "examples/testbed.sculpt"), links="spatial", profile="high_sensitivity").graph
    scenario = dataclasses.replace(load_scenario(ROOT / "examples/scenarios/user_study.toml"), switches=())
    path = folder / f"{engine}-{seed}.sqlite"
    sink = Recorder.create(path, SessionInfo(graph=graph, backend="sim", seed=seed))
    simulate(graph, SimBackend(scenario), scenario, duration=duration, seed=seed, engine=engine, sink=sink)
    report = analyze(path)
    lat, var = report.latency, report.variety
    return lat.median, lat.p95, lat.answered, lat.entries, var.entropy, var.repetition


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--duration", type=float, default=600.0)
    args = parser.parse_args()
    rows: dict[str, np.ndarray] = {}
    print("| engine | seed | latency median s | p95 s | answered | entropy bits | repetition |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for engine in ENGINES:
            out = []
            for seed in range(args.seeds):
                med, p95, answered, entries, entropy, rep = run(engine, seed, args.duration, Path(tmp))
                out.append((med, p95, entropy, rep))
                print(f"| {engine} | {seed} | {med:.3f} | {p95:.3f} | {answered}/{entries} | {entropy:.3f} | {rep:.3f} |")
            rows[engine] = np.array(out, dtype=float)
    print("\n| engine | latency median s | p95 s | entropy bits | repetition |  (median over seeds [min, max])")
    print("|---|---|---|---|---|")
    for engine, a in rows.items():
        cells = [f"{np.median(a[:, k]):.3f} [{a[:, k].min():.3f}, {a[:, k].max():.3f}]" for k in range(4)]
        print(f"| {engine} | " + " | ".join(cells) + " |")
    cycle = 1.0 / 16  # the test bed's I/O cycle (docs/runtime.md "I/O cycle")
    h, p, c = (np.median(rows[e], axis=0) for e in ("hybrid", "prescribed", "cbla"))
    print(f"\nhybrid latency median {h[0]:.3f} s vs prescribed {p[0]:.3f} s + one cycle {cycle:.4f} s: "
          f"{'met' if h[0] <= p[0] + cycle else 'missed'}")
    print(f"hybrid entropy {h[2]:.3f} bits vs 90 % of CBLA's {0.9 * c[2]:.3f}: {'met' if h[2] >= 0.9 * c[2] else 'missed'}")


if __name__ == "__main__":
    main()
