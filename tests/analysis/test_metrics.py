"""Activation metrics (eq. 5.1-5.8) against values computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from sculptor.analysis import metrics
from sculptor.analysis.activation import analyze
from sculptor.analysis.errors import AnalysisError
from sculptor.analysis.ratings import Sample

# small_log, binned at 1 s, zero-order hold:
#   c1.a: [0.3, 0.5, 0.6, 0.0]   (two ticks per bin averaged)
#   c1.b: [0.8, 0.8, 0.2, 0.2]   (ticks at 0 and 2 s, held)
#   c2.a: [nan, 0.4, 0.4, 0.4]   (first tick at 1 s)
A_T = [0.55, 1.7 / 3, 0.4, 0.2]


def test_total_and_cluster_activation_of_the_whole_session(small_log):
    r = analyze(small_log)
    assert r.nodes == 3 and (r.start, r.end) == (0.0, 4.0)
    np.testing.assert_allclose(r.series["total"], A_T)
    assert r.total == pytest.approx(sum(A_T) / 4)
    np.testing.assert_allclose(r.series["c1"], [0.55, 0.65, 0.4, 0.1])
    assert r.clusters == pytest.approx({"c1": 0.425, "c2": 0.4})


def test_a_window_holds_levels_from_before_it(small_log):
    r = analyze(small_log, start=1.0, end=3.0)
    np.testing.assert_allclose(r.times, [1.0, 2.0])
    assert r.total == pytest.approx((1.7 / 3 + 0.4) / 2)
    assert r.clusters["c1"] == pytest.approx((0.65 + 0.4) / 2)


def test_half_second_bins(small_log):
    r = analyze(small_log, start=0.0, end=1.0, width=0.5)
    # bin 0: c1.a 0.2, c1.b 0.8; bin 1: c1.a 0.4, c1.b 0.8 (held); c2.a not yet
    np.testing.assert_allclose(r.series["total"], [0.5, 0.6])


def test_node_selection(small_log):
    r = analyze(small_log, select="c1.*")
    assert r.nodes == 2 and set(r.clusters) == {"c1"}
    with pytest.raises(AnalysisError, match="no nodes matching"):
        analyze(small_log, select="nothing*")


def test_sample_metrics_and_proximal_forms(sample_log):
    r = analyze(sample_log, samples=[Sample(35.5)], visitor=(6, 8))
    s = r.samples[0]
    # interval 35 and the 30 before it: X averages (5..35)/100 = 0.2 and peaks 0.35; Y is 0.5
    assert s.average == pytest.approx((0.2 + 0.5) / 2)
    assert s.peak == pytest.approx((0.35 + 0.5) / 2)
    # distances from (6, 8): X 10, Y 5
    assert s.proximal_average == pytest.approx((0.2 / 10 + 0.5 / 5) / 2)
    assert s.proximal_peak == pytest.approx((0.35 / 10 + 0.5 / 5) / 2)


def test_correlation_with_ratings(sample_log):
    times, ratings = [31.2, 33.9, 36.0, 38.7, 40.1], [1, 3, 2, 5, 4]
    r = analyze(sample_log, samples=[Sample(t, g) for t, g in zip(times, ratings)])
    averages = [(np.mean(np.arange(int(t) - 30, int(t) + 1)) / 100 + 0.5) / 2 for t in times]
    expected = np.corrcoef(averages, ratings)[0, 1]
    assert r.correlation["average"]["r"] == pytest.approx(expected)
    assert r.correlation["average"]["n"] == 5 and 0 < r.correlation["average"]["p"] < 1
    assert "proximal_average" not in r.correlation  # no visitor positions given


def test_a_sample_too_early_is_explained(sample_log):
    with pytest.raises(AnalysisError, match="30 intervals before it"):
        analyze(sample_log, samples=[Sample(10.0)])


def test_an_empty_window_is_explained(small_log):
    with pytest.raises(AnalysisError, match="is empty"):
        analyze(small_log, start=3.0, end=2.0)


def test_proximal_needs_positions(small_log):
    with pytest.raises(AnalysisError, match="no position for node") as exc:
        analyze(small_log, start=0, end=3.1, samples=[Sample(3.05)], visitor=(1, 1), width=0.1)
    assert "--positions" not in str(exc.value)  # analyze has no such option


def test_metric_functions_directly():
    levels = np.array([[0.0, 1.0, np.nan], [0.5, 0.5, 0.5]])
    np.testing.assert_allclose(metrics.total_activation(levels), [0.25, 0.75, 0.5])
    assert metrics.sample_peak(levels) == pytest.approx(0.75)
    assert metrics.sample_average(levels) == pytest.approx(0.5)
    with pytest.raises(ValueError):
        metrics.inverse_distances(np.zeros((1, 2)), (0, 0))


@pytest.mark.parametrize("start, end, message", [
    (45.0, 75.0, "the window 45..75 s is outside session 1 (0..41 s); choose a --trigger or --from/--to inside it"),
    (2000.0, 2030.0, "the window 2000..2030 s is outside session 1 (0..41 s)"),
    (30.0, 60.0, "the window 30..60 s runs past the end of session 1 (0..41 s); end it by 41 s"),
])
def test_a_window_outside_the_session_is_refused_not_held_forward(sample_log, start, end, message):
    with pytest.raises(AnalysisError) as exc:
        analyze(sample_log, start=start, end=end)
    assert message in str(exc.value)


def test_a_window_up_to_the_end_of_the_last_bin_is_inside(sample_log):
    r = analyze(sample_log, start=11.0, end=41.0)
    assert (r.start, r.end) == (11.0, 41.0) and r.times[-1] == 40.0


@pytest.mark.parametrize("t", [41.0, 620.0, 5000.0])
def test_a_sample_after_the_session_is_refused(sample_log, t):
    with pytest.raises(AnalysisError, match=f"the sample at {t:g} s is outside session 1 \\(0..41 s\\)"):
        analyze(sample_log, samples=[Sample(40.5), Sample(t)])


def test_a_floor_position_is_measured_against_3d_nodes_in_the_floor_plane(sample_log, tmp_path, make_tick):
    from sculptor.record import Recorder, SessionInfo

    path = tmp_path / "raised.sqlite"
    graph = {"nodes": [{"name": "X", "cluster": "k", "position": [0, 0, 2.2]},
                       {"name": "Y", "cluster": "k", "position": [3, 4, 1.0]}]}
    with Recorder.create(path, SessionInfo(graph=graph)) as rec:
        for k in range(41):
            rec.tick(make_tick(float(k), "X", k / 100))
            rec.tick(make_tick(float(k) + 0.25, "Y", 0.5))
    raised = analyze(path, samples=[Sample(35.5)], visitor=(6, 8)).samples[0]
    flat = analyze(sample_log, samples=[Sample(35.5)], visitor=(6, 8)).samples[0]
    assert raised.proximal_average == pytest.approx(flat.proximal_average)  # distances 10 and 5 on the floor
    assert raised.proximal_peak == pytest.approx(flat.proximal_peak)


def test_a_3d_visitor_against_2d_nodes_names_where_it_came_from(sample_log):
    with pytest.raises(AnalysisError, match="^r.csv:4: the visitor position has 3 coordinates .* give the visitor as x,y"):
        analyze(sample_log, samples=[Sample(35.5, 1, (6, 8, 1), "r.csv:4")])
    with pytest.raises(AnalysisError, match="^--visitor: the visitor position has 3"):
        analyze(sample_log, samples=[Sample(35.5)], visitor=(6, 8, 1))
