"""Long runs: merging and the region cap keep memory flat, and learning still adapts.

A shorter version (50,000 ticks) of bench/bench_cbla_long_run.py: a
Half-Fin-sized node (3 sensors, 1 action, Half-Fin defaults, at most 6
regions) on `ChangingFinPlant`, whose response changes completely at tick 25,000.
Thresholds (measured when set: 6 regions at most, 9 merges, state-bytes ratio 1.0,
error ratios 1.76 and 1.05):
  regions never exceed max_regions, and some sibling regions were merged;
  engine state bytes in the second half never exceed the first half's maximum by 25 %;
  mean error in the 300 ticks after the change >= 1.4 x the 2,000 before it;
  mean error over the last 2,000 ticks <= 1.15 x the 2,000 before the change.
"""

import numpy as np

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.toy_plants import ChangingFinPlant

N = 50_000
MAX_REGIONS = 6


def _run() -> dict:
    engine = CBLAEngine(n_sensors=3, n_actions=1, seed=0,
                        **{**DEFAULTS_BY_KIND["half_fin"], "max_regions": MAX_REGIONS})
    plant = ChangingFinPlant(seed=0, change_at=N // 2)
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
        "bytes_ratio": max(v for t, v in state_bytes.items() if t >= h)
        / max(v for t, v in state_bytes.items() if t < h),
        "after_ratio": np.nanmean(errors[h:h + 300]) / before,
        "end_ratio": np.nanmean(errors[-2000:]) / before,
    }


def test_bounded_memory_and_relearning_after_the_plant_changes():
    m = _run()
    assert m["most_regions"] <= MAX_REGIONS
    assert m["merges"] > 0
    assert m["bytes_ratio"] <= 1.25
    assert m["after_ratio"] >= 1.4
    assert m["end_ratio"] <= 1.15
