"""The runtime with the real recorder: every tick recorded, snapshots written, --resume continues learning."""

from __future__ import annotations

import sqlite3

import numpy as np

from .graphs import small_graph
from sculptor.cbla import CBLAEngine
from sculptor.graph import ClusterActivity
from sculptor.prescribed import activation_probability
from sculptor.record import Recorder, SessionInfo
from sculptor.runtime import ListSink, Runtime, VirtualClock, simulate
from sculptor.runtime.records import Fanout
from sculptor.backends.sim import Scenario, SimBackend
from sculptor.backends.sim.scenario import PlacedObject


def test_resume_continues_from_the_snapshots_of_the_last_run(tmp_path):
    g, log = small_graph(clusters=2), tmp_path / "run.sqlite"
    rec = Recorder.create(log, SessionInfo(graph=g, seed=1, backend="sim"))
    saved = {}

    def snapshot(node, meta, arrays, t):
        saved[node] = (t, meta)
        rec.snapshot(node, meta, arrays, time=t)

    first = simulate(g, duration=60.0, seed=1, sink=rec, snapshot=snapshot, snapshot_every=20.0)
    assert first.node_ticks == 2 * (60 + 12)
    assert {t for t, _ in saved.values()} == {60.0}  # the last snapshot of every node is taken at the end
    with sqlite3.connect(log) as db:
        assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"

    rec2 = Recorder.resume(log, SessionInfo(graph=g, seed=2, backend="sim"))
    learners = {n: CBLAEngine.from_state(s.meta, s.arrays) for n, s in rec2.snapshots.items()}
    assert {n: e.get_state()[0] for n, e in learners.items()} == {n: m for n, (_, m) in saved.items()}
    regions = {n: len(e.regions()) for n, e in learners.items()}
    sink = ListSink()
    simulate(g, duration=10.0, seed=2, sink=Fanout(rec2, sink), learners=learners)
    firsts = {}
    for r in sink.records:
        firsts.setdefault(r.node, r)
    # each node continues with its restored regions; its first tick does not score the prediction
    # left over from the saved run (the world moved on between the sessions)
    assert {n: (r.regions, r.error) for n, r in firsts.items()} == {n: (regions[n], None) for n in regions}
    assert any(r.error is not None for r in sink.records if r.node == "c1.l0.light")


def test_cluster_activity_probability_follows_the_count_of_active_outputs():
    g = small_graph(start_engine="prescribed")
    activity = ClusterActivity("c1.activity", "c1", ("c1.l0.led", "c1.f0.sma"), 0.3, 0.5, 1.0, 0.9, (0.0, 0.5))
    g = g.__class__(**{**g.__dict__, "activities": (activity,)})
    backend = SimBackend(Scenario(objects=(PlacedObject("c1.l0.ir", 5.0, 60.0, distance=0.15),)))
    rt = Runtime(g, backend, seed=1)
    clock, slot = VirtualClock(), rt.plan.value_slot("node:c1.activity")
    seen = set()
    for t in np.arange(1.0, 40.0, 1.0):
        rt.run(t + 0.05, clock)  # up to the recount at t, before the next I/O cycle
        levels = dict(zip(rt.plan.levels, rt.io.levels))
        n = sum(1 for ch in ("c1.l0.led", "c1.f0.sma") if levels[ch] > 0.3)
        seen.add(n)
        assert rt.values[slot] == activation_probability(n, 0.5, 1.0, 0.9, (0.0, 0.5))
    rt.close()
    assert 0 in seen and 1 in seen  # the LED came on: the count moved
