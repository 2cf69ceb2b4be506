"""The single-node experiment of thesis 5.1 on a plant written here.

Plant (`sculptor.cbla.toy_plants.LightPlant`): LED duty m in [0, 1] ->
ambient-light reading S = 0.1 + 0.8 m^2 + noise with standard deviation
0.0005 + 0.06 m^2, so the dim part is nearly noise-free and the bright part
is noisy. Engine: the Light node's defaults
with least squares and no activation limit, as in the thesis' run.

Thresholds (measured over seeds 0-7, CBLA / random; last measured 2026-12-22 with
issue 19's defaults, children at q = 0 and the compounding quality decay):
  regions at the end >= 3                        (4-5 / -)
  share of actions m < 0.3 in ticks 250-1250 >= 0.55   (0.72-0.84 / 0.28-0.32)
  mean error ticks 1-250 over ticks 2000-2500 >= 2.5   (4.2-7.1 / 1.7-2.4)
  learning region's mean action value ticks 1-60 over ticks 2000-2500 > 10  (21-46 / 9.0-13)
  share of bright actions (m > 0.6) in ticks 1250-2500 >= 0.02  (0.038-0.073 / 0.38-0.41)
The random-action baseline (epsilon fixed at 1) fails the dim-first threshold.

The full pattern of thesis 5.1.3 with examples/single_light.sculpt's
`thesis_2015` profile (the 2015 engine's cumulative action value, children at
q = 0, its random cut search, count-era thresholds), over seeds 0-9
(sculptor.cbla.thesis_5_1):
  every seed ends with >= 2 regions and its error falls >= 1.5 fold (ticks 1-400 over 2000-2500);
  dim first: bright share (m > 0.6) <= 0.1 in the 200 ticks after the first split, in >= 6 of 10 seeds;
  then bright episodes: bright share of ticks 1000-2500 over 500-1000 > 1.3 in >= 6 of 10 seeds.
Measured (2026-12-22): regions 4-7 and error falls 3.0-33.7 fold; dim first in
5 of 10 seeds (after-split bright share 0.01-0.82, median 0.16; 26 of seeds
0-39) and the ratio above 1.3 in 1 of 10 (0.13-3.79, median 0.47; 7 of seeds
0-39), so that test is an expected failure (strict: it fails the suite the
day it passes). Random actions fail it too (dim first 0 of 10, ratio
0.91-1.12). No setting of the profile, and no re-implementation of the 2015
engine's rules, gives the later bright phase on this plant in more than
about 3 seeds of 10 on average: docs/cbla.md, "Behaviour: the single-node
experiment", has the bisection.
"""

from pathlib import Path

import numpy as np
import pytest

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.thesis_5_1 import Pattern, pattern, run_light
from sculptor.cbla.toy_plants import LightPlant
from sculptor.lang import compile_file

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


EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "single_light.sculpt"
THESIS_2015 = compile_file(str(EXAMPLE), profile="thesis_2015").graph.node("light").cbla
SEEDS = range(10)


def thesis_pattern_problems(patterns: list[Pattern]) -> list[str]:
    """What keeps the runs from showing thesis 5.1.3's pattern (thresholds in the module docstring)."""
    problems = []
    if any(p.regions < 2 or p.error_ratio < 1.5 for p in patterns):
        problems.append("some seed did not split or its error did not fall")
    dim_first = sum(p.after_split_bright <= 0.1 for p in patterns)
    if dim_first < 6:
        problems.append(f"dim first after the first split in {dim_first} of {len(patterns)} seeds")
    later = sum(p.late_over_early > 1.3 for p in patterns)
    if later < 6:
        problems.append(f"later bright episodes in {later} of {len(patterns)} seeds")
    return problems


@pytest.fixture(scope="module")
def runs_2015() -> list[Pattern]:
    return [pattern(run_light(THESIS_2015, seed)) for seed in SEEDS]


@pytest.mark.xfail(strict=True, reason="measured: dim first in 5 of 10 seeds, later bright episodes in 1 of 10 "
                                       "(docs/cbla.md, 'Behaviour: the single-node experiment')")
def test_the_2015_profile_shows_the_thesis_pattern(runs_2015):
    assert thesis_pattern_problems(runs_2015) == []


def test_the_2015_profile_splits_and_its_error_falls(runs_2015):
    assert all(p.regions >= 2 and p.error_ratio >= 1.5 for p in runs_2015)


def test_random_actions_fail_the_thesis_pattern():
    random = [pattern(run_light({**THESIS_2015, "exploration": "fixed", "epsilon": 1.0}, seed)) for seed in SEEDS]
    problems = thesis_pattern_problems(random)
    assert any(p.startswith("dim first") for p in problems) and any(p.startswith("later bright") for p in problems)
