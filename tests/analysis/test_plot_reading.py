"""Figures a researcher can read (issue 18, defect 13): nothing hidden, small legends, no lines across gaps,
axes not flattened by the untrained start, the sculpture named, events marked.

Most cases use real logs of real simulations (the single Light node of thesis 5.1 and the test bed with a
trigger and two engine switches); a few use small hand-made logs where a number must be exact.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from matplotlib.colors import to_hex
from matplotlib.image import imread

from sculptor.analysis.plots import MAX_KEYED, plot
from sculptor.cli import main
from sculptor.record import Recorder, SessionInfo

EXAMPLES = Path(__file__).parents[2] / "examples"

SWITCHES = """
[scenario]
name = "trigger-and-switches"
duration = "80s"

[[object]]
in_front_of = "c1.f0.ir_s"
from = "20s"
until = "30s"
distance = 0.1

[[visitor]]
name = "walker"
path = [{ at = "5s", x = -1.0, y = -2.5 }, { at = "15s", near = "c2.f1.ir_f", distance = 0.5 }]

[[touch]]
fin = "c3.f1"
from = "70s"
until = "75s"

[[switch]]
at = "40s"
target = "c1"
engine = "prescribed"

[[switch]]
at = "60s"
target = "c1"
engine = "cbla"
"""


def _simulate(folder: Path, sculpt: str, *args: str) -> Path:
    log = folder / "run.sqlite"
    result = CliRunner().invoke(main, ["simulate", str(EXAMPLES / sculpt), "--log", str(log), *args])
    assert result.exit_code == 0, result.output
    return log


@pytest.fixture(scope="module")
def light_log(tmp_path_factory):
    """Thesis 5.1's single Light node, 2500 ticks of 50 ms (the thesis' run): it splits into many regions, five
    live at the end (after 3000 ticks seven would, more than the legend keys, since children start at q = 0)."""
    return _simulate(tmp_path_factory.mktemp("light"), "single_light.sculpt", "--steps", "2500")


@pytest.fixture(scope="module")
def switch_log(tmp_path_factory):
    """The test bed for 80 s: a visitor walking 5-15 s, an object before c1.f0.ir_s 20-30 s, cluster c1 on its
    rules 40-60 s, Fin c3.f1 touched 70-75 s."""
    folder = tmp_path_factory.mktemp("switch")
    scenario = folder / "switches.toml"
    scenario.write_text(SWITCHES)
    return _simulate(folder, "testbed.sculpt", "--scenario", str(scenario))


def _series(ax):
    return [line for line in ax.lines if line.get_label() != "_event"]


def _segments(line) -> int:
    """How many separate pieces a line is drawn in (NaN breaks it)."""
    finite = np.isfinite(np.asarray(line.get_ydata(), dtype=float))
    return int(np.sum(finite[1:] & ~finite[:-1]) + finite[0]) if len(finite) else 0


def _legend_labels(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def _event_labels(fig) -> list[str]:
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


def _ink(png: Path, colour: str) -> int:
    """Pixels within a small distance of ``colour``."""
    img = imread(png)[:, :, :3]
    rgb = np.array([int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return int(np.sum(np.abs(img - rgb).max(axis=2) < 0.06))


def test_the_best_action_is_drawn_above_the_action_taken(tmp_path, make_tick):
    """Best and taken agree at every tick: the orange dots used to cover the blue ones completely."""
    path = tmp_path / "agree.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        for k in range(300):
            level = (k * 0.37) % 1.0
            rec.tick(make_tick(k * 0.5, "n", level, best_action=level))
    out = tmp_path / "a.png"
    fig = plot(path, "action", out)
    by_label = {c.get_label(): c for c in fig.axes[0].collections}
    taken, best = by_label["action taken"], by_label["best action"]
    assert best.get_zorder() > taken.get_zorder()
    assert np.all(taken.get_facecolors()[:, 3] == 0)  # hollow rings
    assert _ink(out, "#1f77b4") > 0.3 * _ink(out, "#ff7f0e") > 300


def test_a_legend_keeps_to_the_final_regions_in_the_colours_of_fig_5_1(light_log, tmp_path):
    exemplars = plot(light_log, "exemplars", tmp_path / "x.png").axes[0]
    final = {c.get_label().split()[1]: to_hex(c.get_facecolor()[0]) for c in exemplars.collections}
    assert 2 <= len(final) <= MAX_KEYED
    for kind in ("error", "action-value"):
        ax = plot(light_log, kind, tmp_path / f"{kind}.png").axes[0]
        lines = _series(ax)
        regions = {line.get_label() for line in lines}
        assert len(regions) < len(lines), "the run should have regions that were split away"
        labels = _legend_labels(ax)
        assert len(labels) <= MAX_KEYED + 2 and "earlier regions" in labels
        keyed = {line.get_label().split()[1]: to_hex(line.get_color()) for line in lines
                 if line.get_label().startswith("region ")}
        assert keyed == final  # the same regions in the same colours as the exemplars
        assert len(set(keyed.values())) == len(keyed)  # no colour repeated


def test_without_a_snapshot_many_regions_still_make_a_short_legend(tmp_path, make_tick):
    path = tmp_path / "regions.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        for k in range(600):
            rec.tick(make_tick(k * 0.5, "n", 0.5, region=k // 30, regions=20, action_value=0.01 * (k % 7)))
    for kind in ("error", "action-value"):
        ax = plot(path, kind, tmp_path / f"{kind}.png").axes[0]
        assert len(_series(ax)) == 20
        labels = _legend_labels(ax)
        assert labels == [f"region {r}" for r in range(MAX_KEYED)] + ["other regions"]
        assert {to_hex(line.get_color()) for line in _series(ax)[MAX_KEYED:]} == {"#b0b0b0"}


def test_a_region_left_for_300_s_is_drawn_as_two_segments(tmp_path, make_tick):
    path = tmp_path / "gap.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        for t in [*np.arange(0, 100, 0.5), *np.arange(400, 500, 0.5)]:
            rec.tick(make_tick(float(t), "n", 0.5, action_value=0.01))
    for kind, points in (("error", 399), ("action-value", 400)):  # the first tick's error scores no prediction
        line, = _series(plot(path, kind, tmp_path / f"{kind}.png").axes[0])
        assert _segments(line) == 2, kind
        assert np.isfinite(np.asarray(line.get_ydata(), float)).sum() == points  # every point is still drawn


def test_a_node_that_ran_its_rules_for_20_s_has_a_break_in_its_lines(switch_log, tmp_path):
    fig = plot(switch_log, "error", tmp_path / "e.png", nodes=["c1.l0.light", "c2.l0.light"])
    switched, steady = (_series(ax) for ax in fig.axes)
    assert [_segments(line) for line in switched] == [2]  # c1 ran its rules from 40 s to 60 s
    assert [_segments(line) for line in steady] == [1]
    x = np.asarray(switched[0].get_xdata(), float)
    gap = np.flatnonzero(np.isnan(np.asarray(switched[0].get_ydata(), float)))[0]
    assert x[gap - 1] < 40 and x[gap + 1] > 60


def test_the_y_axis_leaves_out_the_untrained_start_but_not_a_later_peak(tmp_path, make_tick):
    path = tmp_path / "spike.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        for k in range(400):
            value = 5.0 if k in (1, 2) else 0.3 if k == 300 else 0.01 * np.sin(k)
            rec.tick(make_tick(k * 0.5, "n", 0.5, action_value=value, error=abs(value) + 0.01))
    for kind in ("error", "action-value"):
        ax = plot(path, kind, tmp_path / f"{kind}.png").axes[0]
        line, = _series(ax)
        x, y = (np.asarray(a, float) for a in line.get_data())
        later = np.nanmax(y[x >= 150])  # the peak at 150 s (smoothed in the error's running mean)
        top = ax.get_ylim()[1]
        assert np.nanmax(y) > top > later, kind  # the start runs off; the later peak is a result and stays
        assert top < 1.5 * later, kind  # fitted to it, not to the start
        assert "off-scale" in ax.get_ylabel()


def test_the_y_axis_is_whole_when_nothing_stands_out(tmp_path, make_tick):
    path = tmp_path / "calm.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        for k in range(400):
            rec.tick(make_tick(k * 0.5, "n", 0.5, action_value=0.01 * np.sin(k)))
    ax = plot(path, "action-value", tmp_path / "q.png").axes[0]
    bottom, top = ax.get_ylim()
    assert bottom < -0.0099 and top > 0.0099 and ax.get_ylabel() == "action value"


def test_the_real_light_nodes_action_value_axis_is_not_flattened(light_log, tmp_path):
    ax = plot(light_log, "action-value", tmp_path / "q.png").axes[0]
    values = np.concatenate([np.asarray(line.get_ydata(), float) for line in _series(ax)])
    assert np.nanmax(values) > 0.5  # its first ticks' spike (the untrained engine)
    assert ax.get_ylim()[1] < 0.1


def test_the_title_names_the_sculpture_and_the_session_after_it(light_log, switch_log, tmp_path, make_tick):
    fig = plot(light_log, "error", tmp_path / "e.png")
    assert fig.get_suptitle() == "Single Light node (thesis 5.1): mean prediction error per region (Fig. 5.3)"
    assert fig.axes[0].get_title(loc="right").startswith("session 1 · ")
    fig = plot(switch_log, "activation", tmp_path / "a.png")
    assert fig.get_suptitle().startswith("Hylozoic Series 3 test bed: ")
    assert "links spatial" in fig.axes[0].get_title(loc="right")
    bare = tmp_path / "bare.sqlite"  # no graph stored: the log's name stands in
    with Recorder.create(bare, SessionInfo()) as rec:
        rec.tick(make_tick(0.0, "n", 0.5))
    assert plot(bare, "activation", tmp_path / "b.png").get_suptitle().startswith("bare.sqlite: ")


def test_switches_triggers_and_board_events_are_marked(switch_log, tmp_path):
    fig = plot(switch_log, "action-value", tmp_path / "q.png", nodes=["c1.l0.light", "c2.l0.light"])
    own, other = fig.axes
    switches = [line for line in own.lines if line.get_label() == "_event"]
    assert sorted(line.get_xdata()[0] for line in switches) == [40.0, 60.0]
    assert not [line for line in other.lines if line.get_label() == "_event"]  # c2 never switched
    for ax in fig.axes:  # the walk, the object before c1.f0.ir_s and the touch shade their spans on every panel
        spans = sorted((p.get_x(), p.get_width()) for p in ax.patches if p.get_label() == "_event")
        assert spans == [(5.0, 10.0), (20.0, 10.0), (70.0, 5.0)]
    labels = _event_labels(fig)
    assert labels[:5] == ["walker walks", "trigger at c1.f0.ir_s", "switch to prescribed", "switch to cbla",
                          "c3.f1 touched"]
    assert len(labels) <= 8 and all(label.startswith("board ") for label in labels[5:])


def test_the_activation_figure_draws_a_sculpture_wide_switch_once(switch_log, tmp_path):
    """Fifteen nodes switched at 40 s and back at 60 s: two lines, not thirty."""
    fig = plot(switch_log, "activation", tmp_path / "a.png")
    lines = [line for line in fig.axes[0].lines if line.get_label() == "_event"]
    assert sorted(line.get_xdata()[0] for line in lines) == [40.0, 60.0]
    assert len(_legend_labels(fig.axes[0])) <= MAX_KEYED + 2
