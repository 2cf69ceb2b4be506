"""The single-node experiment of thesis 5.1 on a plant written here.

Plant (`sculptor.cbla.toy_plants.LightPlant`): LED duty m in [0, 1] ->
ambient-light reading S = 0.1 + 0.8 m^2 + noise with standard deviation
0.0005 + 0.06 m^2, so the dim part is nearly noise-free and the bright part
is noisy. Engine: the Light node's defaults
with least squares and no activation limit, as in the thesis' run.

Thresholds (measured over seeds 0-7 when they were last set, CBLA / random):
  regions at the end >= 3                        (4-6 / -)
  share of actions m < 0.3 in ticks 250-1250 >= 0.55   (0.68-0.87 / 0.28-0.32)
  mean error ticks 1-250 over ticks 2000-2500 >= 2.5   (5.0-8.8 / 1.8-2.4)
  learning region's mean action value ticks 1-60 over ticks 2000-2500 > 10  (27-51 / 9.8-13)
  share of bright actions (m > 0.6) in ticks 1250-2500 >= 0.02  (0.041-0.063 / 0.38-0.41)
The random-action baseline (epsilon fixed at 1) fails the dim-first threshold.
The thesis' later *phase* of bright actions is not asserted: it appears in no
seed, neither here nor in the thesis' own units (bench/study_thesis_5_1.py,
docs/cbla.md).
"""

import numpy as np
import pytest

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.toy_plants import LightPlant

PARAMS = {**DEFAULTS_BY_KIND["light"], "model": "linear", "activation": "none"}
TICKS = 2500


def _run(seed: int, params: dict) -> dict:
    engine = CBLAEngine(n_sensors=1, n_actions=1, seed=seed, **params)
    plant = LightPlant(seed=100 + seed)
    s = plant.initial()
    actions, errors, q_learned = [], [], []
    learning_region = None
    for _ in range(TICKS):
        r = engine.tick(s)
        if learning_region is not None:  # the region that just learnt (it may have split)
            values = {ri.id: ri.action_value for ri in engine.regions()}
            q_learned.append(values.get(learning_region, np.nan))
        learning_region = r.region
        m = float(r.action[0])
        actions.append(m)
        errors.append(np.nan if r.error is None else r.error)
        s = plant.step(r.action)
    a, e, q = np.array(actions), np.array(errors), np.abs(np.array(q_learned))
    regions = engine.regions()
    return {
        "regions": len(regions),
        "cut_along_m": any(np.isfinite(ri.lo[1]) or np.isfinite(ri.hi[1]) for ri in regions),
        "dim_first": np.mean(a[250:1250] < 0.3),
        "error_ratio": np.nanmean(e[1:250]) / np.nanmean(e[2000:]),
        "value_ratio": np.nanmean(q[:60]) / np.nanmean(q[2000:]),
        "bright_later": np.mean(a[1250:] > 0.6),
    }


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_cbla_splits_explores_dim_first_and_learns(seed):
    m = _run(seed, PARAMS)
    assert m["regions"] >= 3 and m["cut_along_m"]
    assert m["dim_first"] >= 0.55
    assert m["error_ratio"] >= 2.5
    assert m["value_ratio"] > 10
    assert m["bright_later"] >= 0.02


@pytest.mark.parametrize("seed", [0, 1])
def test_random_actions_fail_the_thresholds(seed):
    m = _run(seed, {**PARAMS, "exploration": "fixed", "epsilon": 1.0})
    assert m["dim_first"] < 0.55
