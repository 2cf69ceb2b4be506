"""The single-node experiment of thesis 5.1 on `LightPlant`: one seeded run and the measures of its pattern.

Thesis 5.1.3: random actions at first, then a focus on the dim, easy part
after the first split, then episodes in the bright, noisy part. The test
(tests/cbla/test_single_node.py) and the study (bench/study_thesis_5_1.py)
measure runs with these functions, so both measure the same thing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from sculptor.cbla.engine import CBLAEngine
from sculptor.cbla.toy_plants import LightPlant

#: Ticks of the thesis' run.
TICKS = 2500
#: An action above this duty is bright.
BRIGHT = 0.6
#: Ticks after the first split over which the dim focus is measured.
AFTER_SPLIT = 200


@dataclass(frozen=True)
class Trace:
    """Per tick: the action taken, the prediction error scored (NaN when none) and the number of regions."""

    actions: np.ndarray
    errors: np.ndarray
    regions: np.ndarray


@dataclass(frozen=True)
class Pattern:
    """The measures of one run that the thesis' description of Figure 5.2 speaks about."""

    regions: int                 # leaf regions at the end
    first_split: int | None      # tick of the first split (None: never)
    after_split_bright: float    # bright share in the AFTER_SPLIT ticks after the first split
    bright_early: float          # bright share in ticks 500-1000
    bright_late: float           # bright share in ticks 1000-2500
    error_ratio: float           # mean error in ticks 1-400 over that in ticks 2000-2500

    @property
    def late_over_early(self) -> float:
        """The bright share of ticks 1000-2500 over that of ticks 500-1000 (above 1: a later bright phase)."""
        return self.bright_late / max(self.bright_early, 1e-9)


def run_light(params: Mapping[str, Any], seed: int, ticks: int = TICKS) -> Trace:
    """One run of an engine with ``params`` on ``LightPlant(seed = 100 + seed)`` (normalised readings)."""
    engine = CBLAEngine(n_sensors=1, n_actions=1, seed=seed, **params)
    plant = LightPlant(seed=100 + seed)
    s = plant.initial()
    actions, errors, regions = np.empty(ticks), np.full(ticks, np.nan), np.empty(ticks, dtype=int)
    for t in range(ticks):
        r = engine.tick(s)
        actions[t] = r.action[0]
        if r.error is not None:
            errors[t] = r.error
        regions[t] = r.regions
        s = plant.step(r.action)
    return Trace(actions, errors, regions)


def pattern(trace: Trace) -> Pattern:
    """The measures of one run of TICKS ticks."""
    a, split = trace.actions > BRIGHT, trace.regions > 1
    first = int(np.argmax(split)) if split.any() else None
    after = float(np.mean(a[first:first + AFTER_SPLIT])) if first is not None else float("nan")
    return Pattern(int(trace.regions[-1]), first, after, float(np.mean(a[500:1000])), float(np.mean(a[1000:])),
                   float(np.nanmean(trace.errors[1:400]) / np.nanmean(trace.errors[2000:])))
