"""Action selection, activation (output cap, idle mode) and resume."""

import numpy as np

from sculptor.cbla import DEFAULTS_BY_KIND, CBLAEngine
from sculptor.cbla.toy_plants import LightPlant


def test_tick_result_fields_and_first_tick_learns_nothing():
    e = CBLAEngine(n_sensors=2, seed=0)
    r = e.tick([0.1, 0.2])
    assert r.error is None and r.regions == 1 and r.region == 0
    assert r.action.shape == (1,) and r.prediction.shape == (2,) and r.best_action.shape == (1,)
    assert 0.0 <= r.action[0] <= 1.0 and r.m_max == 1.0 and r.idle is False
    r2 = e.tick([0.3, 0.2])
    assert isinstance(r2.error, float)
    assert e.regions()[0].n_exemplars == 1


def test_resume_forgets_the_pending_prediction():
    e = CBLAEngine(n_sensors=1, seed=0)
    e.tick([0.1])
    e.tick([0.2])
    r = e.resume([0.9])          # the prescribed engine acted meanwhile
    assert r.error is None
    assert e.regions()[0].n_exemplars == 1
    r = e.tick([0.4])            # learns from the transition the engine caused after resume
    assert r.error is not None and e.regions()[0].n_exemplars == 2
    sm = e.regions()[0].sm
    assert sm[-1, 0] == 0.9      # S(t) of the new exemplar is the resume reading


def test_discrete_actions_are_taken_from_the_list():
    e = CBLAEngine(n_sensors=1, seed=0, actions=[0, 1, 2, 3], action_range=(0, 3))
    seen = {float(e.tick([0.5]).action[0]) for _ in range(200)}
    assert seen == {0.0, 1.0, 2.0, 3.0}


def test_fixed_epsilon_one_is_a_random_policy():
    e = CBLAEngine(n_sensors=1, seed=0, exploration="fixed", epsilon=1.0)
    rs = [e.tick([0.5]) for _ in range(300)]
    assert all(r.explored and r.epsilon == 1.0 for r in rs)


def test_sigmoid_cap_limits_the_output_while_potential_is_low():
    # a constant plant: nothing to learn, so the relative action value stays small
    e = CBLAEngine(n_sensors=1, seed=0, activation="sigmoid", sigmoid_b=0.05, sigmoid_c=20.0,
                   sigmoid_d=0.9, sensitivity=1.0)
    rs = [e.tick([0.5]) for _ in range(400)]
    for r in rs[50:]:
        assert r.m_max < 0.2
        assert r.action[0] <= r.m_max + 1e-12


def test_idle_mode_chooses_the_least_power_action_when_nothing_is_left_to_learn():
    e = CBLAEngine(n_sensors=1, seed=0, activation="idle", idle_min_active=5, idle_window=10,
                   idle_probability=0.9, action_range=(0.2, 1.0))
    rs = [e.tick([0.5]) for _ in range(600)]
    late = rs[300:]
    idle = [r for r in late if r.idle]
    assert len(idle) > 0.5 * len(late)
    at_idle_action = sum(r.action[0] == 0.2 for r in idle)
    assert at_idle_action > 0.75 * len(idle)    # idle_probability 0.9, threshold with margin


def test_no_global_random_state_is_used():
    np.random.seed(0)
    before = np.random.random()
    np.random.seed(0)
    e = CBLAEngine(n_sensors=1, seed=1)
    for _ in range(50):
        e.tick([0.3])
    assert np.random.random() == before


def test_region_lookup_finds_the_leaf_holding_each_chosen_action():
    """With several regions, the reported region's bounds contain [S, M] (1 and 2 actions)."""
    for n_actions in (1, 2):
        e = CBLAEngine(n_sensors=2, n_actions=n_actions, seed=2, split_threshold=20,
                       exploration="fixed", epsilon=0.5)
        rng = np.random.default_rng(0)
        s = np.array([0.2, 0.4])
        checked = 0
        for _ in range(1500):
            r = e.tick(s)
            if r.regions > 3:
                info = {ri.id: ri for ri in e.regions()}[r.region]
                sm = np.concatenate([s, r.action])
                assert np.all(info.lo <= sm) and np.all(sm < info.hi)
                checked += 1
            s = np.clip(0.5 * s + 0.4 * r.action.mean() + 0.05 * rng.normal(size=2), 0, 1)
        assert checked > 500


def test_regions_describe_bounds_models_and_exemplars_for_plots():
    e = CBLAEngine(n_sensors=1, seed=0, split_threshold=30, exploration="fixed", epsilon=1.0)
    s = np.array([0.1])
    for _ in range(400):
        r = e.tick(s)
        s = np.array([0.1 + 0.8 * r.action[0] ** 2])
    infos = e.regions()
    assert len(infos) == r.regions >= 2
    assert sum(i.n_exemplars for i in infos) == 399
    for i in infos:
        assert i.coef.shape == (1, 2) and i.intercept.shape == (1,)
        assert i.sm.shape == (i.n_exemplars, 2) and i.s_next.shape == (i.n_exemplars, 1)
        assert np.all((i.lo <= i.sm) & (i.sm < i.hi))
        # the region's linear model predicts its own exemplars well (noise-free plant)
        pred = i.sm @ i.coef.T + i.intercept
        assert np.sqrt(np.mean((pred - i.s_next) ** 2)) < 0.05


def test_sigmoid_cap_on_a_discrete_list_keeps_only_actions_below_the_cap():
    e = CBLAEngine(n_sensors=1, seed=0, actions=[0.0, 0.25, 0.5, 1.0], activation="sigmoid",
                   sigmoid_b=0.3, sigmoid_c=20.0, sigmoid_d=0.9, sensitivity=1.0)
    rs = [e.tick([0.5]) for _ in range(300)]
    for r in rs[50:]:
        assert r.m_max < 0.5
        assert r.action[0] <= r.m_max  # 0.0 or 0.25 only, never above the cap
    assert {float(r.action[0]) for r in rs[50:]} <= {0.0, 0.25}


def test_the_error_is_attributed_to_the_region_that_made_the_prediction():
    engine = CBLAEngine(n_sensors=1, seed=0, **{**DEFAULTS_BY_KIND["light"], "model": "linear", "activation": "none"})
    plant = LightPlant(seed=0)
    s = plant.initial()
    previous = engine.tick(s)
    assert previous.error is None and previous.error_region is None
    moved = 0
    for _ in range(1500):
        s = plant.step(previous.action)
        r = engine.tick(s)
        assert r.error_region == previous.region  # the prediction scored now was made in that region
        moved += r.region != r.error_region
        previous = r
    assert moved > 50  # the chosen action's region often differs from the scored one
