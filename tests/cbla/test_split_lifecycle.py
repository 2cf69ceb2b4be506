"""A split's life: retraction and the lock (thesis 3.1.5), the children's
quality threshold, and merging to make room under the region cap.

Seeded runs of the real engine with random actions (epsilon fixed at 1), on
plants written here; the tree's own counters and fields are read directly.
"""

import numpy as np
import pytest

from sculptor.cbla import CBLAEngine
from sculptor.cbla import tree as tree_module

from .spies import record_results


def _engine(**params) -> CBLAEngine:
    base = dict(exploration="fixed", epsilon=1.0, mean_error_threshold=0.0, split_threshold_growth=1.0)
    return CBLAEngine(n_sensors=1, n_actions=1, seed=0, **{**base, **params})


def test_a_split_below_the_quality_threshold_is_retracted_and_locked():
    engine = _engine(split_threshold=30, split_quality=0.3, split_lock_count=10)
    engine.tick([0.5])
    attempts = []
    real = engine.tree_._try_split

    def counted(region):
        attempts.append(region.count)
        real(region)

    engine.tree_._try_split = counted
    noise = np.random.default_rng(1)
    s = [0.5]
    for _ in range(120):
        r = engine.tick(s)
        assert r.regions == 1  # pure noise: no cut reaches quality 0.3
        s = [float(noise.normal(0.5, 0.1))]
    # first attempt once N > tau1 = 30, then one after every 10 locked appends
    assert attempts[:4] == [31, 42, 53, 64]
    assert engine.splits_ == 0


def test_children_inherit_the_achieved_quality_times_the_decay(monkeypatch):
    cuts = record_results(monkeypatch, tree_module, "find_cut")
    engine = _engine(split_threshold=30, split_quality=0.3, split_quality_decay=0.9)
    s = [0.5]
    for _ in range(40):
        r = engine.tick(s)
        s = [0.1 if r.action[0] < 0.5 else 0.9]  # a step: a clean cut at m = 0.5
    assert engine.splits_ == 1
    children = [engine.tree_.regions[i] for i in (engine.tree_.regions[0].left, engine.tree_.regions[0].right)]
    assert [c.quality_threshold for c in children] == pytest.approx([cuts[0].quality * 0.9] * 2)
    assert cuts[0].quality > 0.9


def test_at_the_region_cap_a_split_first_merges_the_closest_sibling_leaves():
    engine = _engine(split_threshold=20, split_quality=0.0, max_regions=3, merge_tolerance=0.0)
    levels = (0.1, 0.3, 0.6, 0.9)  # four steps, so every region keeps wanting to split
    s = [0.5]
    most = 0
    for _ in range(600):
        r = engine.tick(s)
        most = max(most, r.regions)
        s = [levels[min(int(r.action[0] * 4), 3)]]
    assert most == 3  # the cap holds ...
    assert engine.merges_ > 0  # ... by merging (tolerance 0: no pair is ever "equivalent")
    assert engine.splits_ >= 2 + engine.merges_  # every merge made room for one more split
