"""The figures render from a real engine's log and show what they claim (artists and pixels)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.collections import PathCollection
from matplotlib.image import imread

from sculptor.analysis.errors import AnalysisError
from sculptor.analysis.plots import MAX_KEYED, plot, region_colours
from sculptor.cbla import CBLAEngine
from sculptor.record import Recorder, SessionInfo


@pytest.fixture(scope="module")
def engine_log(tmp_path_factory):
    """A light-like node learning S(t+1) = 0.2 + 0.6 M with noise growing with M, seed 3, 600 ticks."""
    path = tmp_path_factory.mktemp("plots") / "engine.sqlite"
    rng = np.random.default_rng(0)
    engine = CBLAEngine(n_sensors=1, n_actions=1, seed=3, model="linear", split_threshold=40, split_lock_count=1,
                        activation="idle", idle_enter_threshold=1.5, idle_exit_threshold=20.0, idle_min_active=20,
                        idle_window=30)
    s = np.array([0.1])
    with Recorder.create(path, SessionInfo(clusters={"c1.light0": "c1", "c2.led": "c2"})) as rec:
        for k in range(600):
            r = engine.tick(s)
            m = float(r.action[0])
            rec.tick({"time": k * 0.5, "node": "c1.light0", "engine": "cbla", "sensors": s, "output": m,
                      "prediction": r.prediction, "error": r.error, "region": r.region, "regions": r.regions,
                      "action_value": r.action_value, "best_action": r.best_action, "epsilon": r.epsilon,
                      "explored": r.explored, "relative_action_value": r.relative_action_value, "m_max": r.m_max,
                      "idle": r.idle})
            rec.tick({"time": k * 0.5, "node": "c2.led", "engine": "prescribed", "sensors": [0.0],
                      "output": 1.0 if 100 <= k * 0.5 < 130 else 0.0})
            s = np.array([np.clip(0.2 + 0.6 * m + rng.normal(0, 0.01 + 0.1 * m), 0, 1)])
        rec.event(100.0, "trigger", None, {"where": "c2"})
        meta, arrays = engine.get_state()
        rec.snapshot("c1.light0", meta, arrays, time=299.5)
    return path, engine


def _ink(png, colour=None):
    """Fraction of pixels that are not white (or, with ``colour``, close to that colour)."""
    img = imread(png)[:, :, :3]
    if colour is None:
        return float(np.mean(img.min(axis=2) < 0.9))
    rgb = np.array([int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return float(np.mean(np.abs(img - rgb).max(axis=2) < 0.06))


def _event_labels(fig):
    """The entries of the figure's event legend (below the panels)."""
    return [text.get_text() for legend in fig.legends for text in legend.get_texts()]


def _series(ax):
    """The panel's data lines (the vertical event lines are labelled ``_event``)."""
    return [line for line in ax.lines if line.get_label() != "_event"]


def test_exemplars_by_region_with_models(engine_log, tmp_path):
    path, engine = engine_log
    regions = engine.regions()
    assert len(regions) >= 2, "the fixture should have split at least once"
    out = tmp_path / "ex.png"
    fig = plot(path, "exemplars", out)
    ax = fig.axes[0]
    scatters = [c for c in ax.collections if isinstance(c, PathCollection)]
    drawn = [r for r in regions if len(r.sm)]
    assert [len(c.get_offsets()) for c in scatters] == [len(r.sm) for r in drawn]
    assert len(ax.lines) == len(drawn)  # one model line per region
    assert sum(len(r.sm) for r in drawn) == sum(r.n_exemplars for r in drawn)
    big = max(drawn, key=lambda r: len(r.sm))
    # Its points are drawn in its colour: far more of it than of a colour no region uses
    # (its 500 exemplars may crowd into a small patch, so no fixed area is promised).
    colours = region_colours([r.id for r in regions])
    unused = next(c for c in ("#17becf", "#bcbd22", "#8c564b", "#e377c2") if c not in colours.values())
    assert _ink(out, colours[big.id]) > max(0.0005, 20 * _ink(out, unused))
    assert _ink(out) > 0.02


def test_action_and_best_action(engine_log, tmp_path):
    path, _ = engine_log
    out = tmp_path / "a.png"
    fig = plot(path, "action", out, nodes=["c1.light0"])
    offsets = {c.get_label(): c.get_offsets() for c in fig.axes[0].collections}
    assert {k: len(o) for k, o in offsets.items() if not k.startswith("_")} == {"action taken": 600, "best action": 600}
    assert _ink(out, "#ff7f0e") > 0.002 and _ink(out, "#1f77b4") > 0.002


def test_error_per_region(engine_log, tmp_path):
    path, _ = engine_log
    out = tmp_path / "e.png"
    fig = plot(path, "error", out)
    lines = _series(fig.axes[0])
    labels = [line.get_label() for line in lines]
    keyed = [lab for lab in labels if lab.startswith("region ")]
    assert len(labels) >= 2 and keyed and set(labels) - set(keyed) <= {"earlier regions"}
    biggest = max((line for line in lines if line.get_label() in keyed), key=lambda line: len(line.get_xdata()))
    assert _ink(out, biggest.get_color()) > 0.0005


def test_action_value_with_idle_marks(engine_log, tmp_path):
    path, _ = engine_log
    out = tmp_path / "q.png"
    fig = plot(path, "action-value", out)
    ax = fig.axes[0]
    idle = [c for c in ax.collections if c.get_label() == "idle"]
    assert len(ax.lines) >= 2
    assert idle and len(idle[0].get_offsets()) > 0, "the fixture's engine should have idled"
    assert _ink(out) > 0.01


def test_activation_with_trigger(engine_log, tmp_path):
    path, _ = engine_log
    out = tmp_path / "act.png"
    fig = plot(path, "activation", out)
    ax = fig.axes[0]
    by_label = {line.get_label(): line for line in ax.lines}
    assert {"total", "cluster c1", "cluster c2", "_event"} <= set(by_label)
    x, y = by_label["cluster c2"].get_data()
    assert np.all(np.asarray(y)[(np.asarray(x) >= 100) & (np.asarray(x) < 130)] == 1.0)
    assert _event_labels(fig) == ["trigger"]  # the fixture's trigger has no end: a line, not a span
    assert np.asarray(by_label["_event"].get_xdata())[0] == 100.0
    height, width = imread(out).shape[:2]
    assert _ink(out, "#d62728") * height * width > 150  # the red trigger line is visible: 150 px and more


def test_exemplars_need_a_snapshot(tmp_path):
    path = tmp_path / "nosnap.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        rec.tick({"time": 0.0, "node": "c1.n", "engine": "cbla", "output": 0.1, "region": 0})
    with pytest.raises(AnalysisError, match="no snapshot"):
        plot(path, "exemplars", tmp_path / "x.png")


def test_a_session_without_a_learner_says_which_figure_it_can_draw(tmp_path):
    path = tmp_path / "rules.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        for k in range(20):
            rec.tick({"time": k * 0.5, "node": "c1.fin", "engine": "prescribed", "sensors": [0.0], "output": k % 2})
    for kind in ("exemplars", "action", "error", "action-value"):
        with pytest.raises(AnalysisError, match=r"no CBLA ticks: its nodes ran prescribed rules.*--kind activation"):
            plot(path, kind, tmp_path / f"{kind}.png")
        assert not (tmp_path / f"{kind}.png").exists()
    plot(path, "activation", tmp_path / "activation.png")
    assert _ink(tmp_path / "activation.png") > 0.02


def test_one_panel_per_node(engine_log, tmp_path):
    path, _ = engine_log
    out = tmp_path / "two.png"
    fig = plot(path, "action-value", out, nodes=["c1.light0", "c2.led"])
    assert [ax.get_title(loc="left") for ax in fig.axes] == ["c1.light0", "c2.led"]
    assert len(_series(fig.axes[0])) >= 2 and not _series(fig.axes[1])  # the prescribed node has no action values
    assert imread(out).shape[0] > 700  # two stacked panels


def test_each_error_is_drawn_for_the_region_that_made_the_prediction(tmp_path, make_tick):
    """Rows alternate regions 0, 1, 0, 1 ...; a prediction made in region 0 always errs by 0.1, in 1 by 0.5.

    Row k's error scores row k-1's prediction, so region 0's line must be all 0.1 and region 1's all 0.5
    (grouping by the row's own region would swap them).
    """
    path = tmp_path / "alternating.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        for k in range(40):
            previous = (k - 1) % 2
            rec.tick(make_tick(k * 0.5, "n", 0.5, region=k % 2, regions=2,
                               error=None if k == 0 else (0.1 if previous == 0 else 0.5)))
    fig = plot(path, "error", tmp_path / "e.png")
    lines = {line.get_label(): line.get_ydata() for line in _series(fig.axes[0])}
    assert set(lines) == {"region 0", "region 1"}
    np.testing.assert_allclose(lines["region 0"], 0.1)
    np.testing.assert_allclose(lines["region 1"], 0.5)


@pytest.mark.parametrize("name, start", [("act.svg", b"<?xml"), ("act.PDF", b"%PDF-"), ("act", b"\x89PNG")])
def test_the_output_extension_chooses_the_format(engine_log, tmp_path, name, start):
    path, _ = engine_log
    out = tmp_path / name
    plot(path, "activation", out)
    data = out.read_bytes()
    assert data.startswith(start) and len(data) > 10_000  # a vector file for a paper, or a PNG by default


def test_an_extension_it_cannot_write_is_refused_before_drawing(engine_log, tmp_path):
    path, _ = engine_log
    out = tmp_path / "act.jpg"  # it used to get PNG bytes under a .jpg name
    with pytest.raises(AnalysisError, match=r"act\.jpg: cannot draw a \.jpg file; name the output \.png, \.svg or \.pdf"):
        plot(path, "activation", out)
    assert not out.exists()
