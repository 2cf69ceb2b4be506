"""Does the engine explore the bright, noisy part of thesis 5.1 *later*? A reproducible study.

Runs the single Light node of thesis 5.1 (`LightPlant`, Light defaults, least
squares, no activation limit) for 2,500 ticks on several seeds and prints,
per variant, the share of bright actions (m > 0.6) in ticks 250-1000 and
1500-2500 and their ratio. A later bright phase would show as a ratio well
above 1 on every seed; random actions give about 1.

The variants are the faithful engine on sculptor's 0..1 readings, and the
literal replication in the thesis' own units: readings in 12-bit counts
(x 4095), so tau2, q_min, q_max and the initial error 1.0 mean what they
meant there, with adaptive epsilon (eq. 3.1) or the original's fixed 0.3.
See docs/cbla.md, "Behaviour: the single-node experiment".

    python bench/study_thesis_5_1.py [--seeds 10]
"""

from __future__ import annotations

import argparse

import numpy as np

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.toy_plants import LightPlant

BASE = {**DEFAULTS_BY_KIND["light"], "model": "linear", "activation": "none"}
COUNTS = 4095.0
#: name -> (engine parameters over BASE, reading scale)
VARIANTS = {
    "faithful, 0..1 readings": ({}, 1.0),
    "thesis units (counts), adaptive epsilon": ({}, COUNTS),
    "thesis units (counts), fixed epsilon 0.3": ({"exploration": "fixed", "epsilon": 0.3}, COUNTS),
    "random actions": ({"exploration": "fixed", "epsilon": 1.0}, 1.0),
}
TICKS = 2500


def bright_shares(seed: int, params: dict, scale: float) -> tuple[float, float]:
    """Share of actions m > 0.6 in ticks 250-1000 and 1500-2500 of one seeded run."""
    engine = CBLAEngine(n_sensors=1, n_actions=1, seed=seed, **{**BASE, **params})
    plant = LightPlant(seed=100 + seed)
    s = plant.initial() * scale
    actions = np.empty(TICKS)
    for t in range(TICKS):
        r = engine.tick(s)
        actions[t] = r.action[0]
        s = plant.step(r.action) * scale
    return float(np.mean(actions[250:1000] > 0.6)), float(np.mean(actions[1500:] > 0.6))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    print("| variant | bright share, ticks 250-1000 | ticks 1500-2500 | late/early, lowest | median |")
    print("|---|---|---|---|---|")
    for name, (params, scale) in VARIANTS.items():
        shares = np.array([bright_shares(seed, params, scale) for seed in range(args.seeds)])
        ratio = shares[:, 1] / np.maximum(shares[:, 0], 1e-9)
        print(f"| {name} | {shares[:, 0].mean():.3f} | {shares[:, 1].mean():.3f} "
              f"| {ratio.min():.2f} | {np.median(ratio):.2f} |")


if __name__ == "__main__":
    main()
