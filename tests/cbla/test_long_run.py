"""Long runs: merging and the region cap keep memory flat, and learning still adapts.

A shorter version (50,000 ticks) of bench/bench_cbla_long_run.py: a
Half-Fin-sized node (3 sensors, 1 action, Half-Fin defaults, at most 6
regions) on `ChangingFinPlant`, whose response changes completely at tick 25,000.
Thresholds (measured with seed 2 when set: 6 regions at most, 2 merges, state
0.9995 x the bound (6 leaves, 5 internal regions), error ratios 1.69 and 1.02; over seeds 0-5 the error
ratios were 1.59-2.08 and 1.02-1.09, and seeds 0 and 3 merged nothing in
50,000 ticks, which is why seed 2 is the one tested):
  regions never exceed max_regions, and some sibling regions were merged;
  engine state bytes never exceed max_regions x those of a fresh engine (one leaf's
  preallocated storage plus the small per-engine arrays: a bound that holds only
  while the region count is bounded);
  mean error in the 300 ticks after the change >= 1.4 x the 2,000 before it;
  mean error over the last 2,000 ticks <= 1.15 x the 2,000 before the change.
"""

import numpy as np

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.toy_plants import ChangingFinPlant

N = 50_000
MAX_REGIONS = 6
SEED = 2


def _run(seed: int = SEED) -> dict:
    engine = CBLAEngine(n_sensors=3, n_actions=1, seed=seed,
                        **{**DEFAULTS_BY_KIND["half_fin"], "max_regions": MAX_REGIONS})
    plant = ChangingFinPlant(seed=seed, change_at=N // 2)
    fresh = sum(a.nbytes for a in engine.get_state()[1].values())
    s = plant.initial()
    errors = np.full(N, np.nan)
    state_bytes = {}
    most = 0
    for t in range(N):
        r = engine.tick(s)
        most = max(most, r.regions)
        s = plant.step(r.action)
        if r.error is not None:
            errors[t] = r.error
        if t % 5000 == 4999:
            state_bytes[t] = sum(a.nbytes for a in engine.get_state()[1].values())
    h = N // 2
    before = np.nanmean(errors[h - 2000:h])
    return {
        "most_regions": most,
        "merges": engine.merges_,
        "bytes_ratio": max(state_bytes.values()) / (MAX_REGIONS * fresh),
        "after_ratio": np.nanmean(errors[h:h + 300]) / before,
        "end_ratio": np.nanmean(errors[-2000:]) / before,
    }


def test_bounded_memory_and_relearning_after_the_plant_changes():
    m = _run()
    assert m["most_regions"] <= MAX_REGIONS
    assert m["merges"] > 0
    assert m["bytes_ratio"] <= 1.0
    assert m["after_ratio"] >= 1.4
    assert m["end_ratio"] <= 1.15
