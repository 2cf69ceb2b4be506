"""Latency and variety on hand-made logs whose answers are worked out by hand (docs/cbla.md "Reflex")."""

from __future__ import annotations

import math

import pytest

from sculptor.analysis.activation import analyze
from sculptor.contracts.ticks import TickRecord
from sculptor.record import Recorder, SessionInfo
from tests.runtime.graphs import small_graph

LIGHT, IR = "c1.l0.light", "c1.l0.ir"  # the Light reads its IR in its prescribed rule


def _log(path, ticks, events=()):
    with Recorder.create(path, SessionInfo(graph=small_graph(fins=0), backend="sim")) as rec:
        for t, node, engine, output in ticks:
            rec.tick(TickRecord(t, node, engine, [0.0, 0.0], output))
        for e in events:
            rec.event(*e)
    return path


def test_latency_is_the_time_from_a_cone_entry_to_the_first_output_change(tmp_path):
    ticks = [(0.0, LIGHT, "cbla", 0.0), (9.0, LIGHT, "cbla", 0.0), (10.5, LIGHT, "cbla", 0.0),
             (11.0, LIGHT, "cbla", 0.5),                       # answers the entry at 10.0 after 1.0 s
             (20.25, LIGHT, "reflex", 1.0),                    # answers the entry at 20.0 after 0.25 s
             (30.0, LIGHT, "cbla", 1.0), (45.0, LIGHT, "cbla", 0.2),  # 15 s after 30, but the cone was left at 32
             (59.0, LIGHT, "cbla", 0.2)]
    events = [(10.0, "cone", IR, {"entered": True}), (12.0, "cone", IR, {"entered": False}),
              (20.0, "cone", IR, {"entered": True}), (21.0, "cone", IR, {"entered": False}),
              (30.0, "cone", IR, {"entered": True}), (32.0, "cone", IR, {"entered": False}),
              (40.0, "cone", "c1.l0.als", {"entered": True})]      # a CBLA input of the Light: answered at 45.0
    lat = analyze(_log(tmp_path / "a.sqlite", ticks, events)).latency
    assert (lat.entries, lat.answered) == (4, 3)
    assert sorted(lat.latencies) == [0.25, 1.0, 5.0]
    assert lat.median == pytest.approx(1.0)
    assert lat.p95 == pytest.approx(1.0 + 0.9 * 4.0)


def test_variety_is_the_mean_entropy_per_window_and_the_share_of_repeated_actions(tmp_path):
    # window 0..10 s alternates two bins (1 bit), window 10..20 s holds one bin (0 bits)
    ticks = [(float(t), LIGHT, "cbla", 0.05 if t % 2 == 0 or t >= 10 else 0.95) for t in range(20)]
    var = analyze(_log(tmp_path / "v.sqlite", ticks)).variety
    assert var.windows == 2
    assert var.entropy == pytest.approx(0.5)
    assert var.actions == 19 and var.repetition == pytest.approx(9 / 19)


def test_a_log_without_cone_events_has_no_latency(tmp_path):
    ticks = [(float(t), LIGHT, "cbla", (t % 10) / 10) for t in range(10)]  # ten bins, one window
    report = analyze(_log(tmp_path / "n.sqlite", ticks))
    assert report.latency.entries == 0 and report.latency.median is None
    assert report.variety.entropy == pytest.approx(math.log2(10)) and report.variety.repetition == 0.0
    assert report.to_dict()["latency"]["median"] is None
