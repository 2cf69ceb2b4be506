"""The runtime with the real recorder: every tick recorded, snapshots written, --resume continues learning."""

from __future__ import annotations

import sqlite3

import numpy as np

from .graphs import small_graph
from sculptor.cbla import CBLAEngine
from sculptor.graph import ClusterActivity
from sculptor.prescribed import activation_probability
from sculptor.record import Recorder, SessionInfo
from sculptor.runtime import ListSink, Runtime, Switch, VirtualClock, simulate
from sculptor.contracts.blocks import BlockLayout, TickBlock
from sculptor.contracts.ticks import ENGINE_CODES, TickRecord
from sculptor.runtime.records import Fanout
from sculptor.backends.sim import Scenario, SimBackend
from sculptor.backends.sim.scenario import PlacedObject


def test_resume_continues_from_the_snapshots_of_the_last_run(tmp_path):
    g, log = small_graph(clusters=2), tmp_path / "run.sqlite"
    rec = Recorder.create(log, SessionInfo(graph=g, seed=1, backend="sim"))
    saved = {}

    def snapshot(t, states):
        states = list(states)
        saved.update((node, (t, meta)) for node, meta, _ in states)
        rec.snapshot_round(t, states)

    first = simulate(g, SimBackend(), duration=60.0, seed=1, sink=rec, snapshot=snapshot, snapshot_every=20.0)
    assert first.node_ticks == 2 * (60 + 12)
    assert {t for t, _ in saved.values()} == {60.0}  # the last snapshot of every node is taken at the end
    with sqlite3.connect(log) as db:
        assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"

    rec2 = Recorder.resume(log, SessionInfo(graph=g, seed=2, backend="sim"))
    learners = {n: CBLAEngine.from_state(s.meta, s.arrays) for n, s in rec2.snapshots.items()}
    assert {n: e.get_state()[0] for n, e in learners.items()} == {n: m for n, (_, m) in saved.items()}
    regions = {n: len(e.regions()) for n, e in learners.items()}
    sink = ListSink()
    simulate(g, SimBackend(), duration=10.0, seed=2, sink=Fanout(rec2, sink), learners=learners)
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


def _ticks(path):
    with sqlite3.connect(path) as db:
        names = dict(db.execute("SELECT id, name FROM nodes"))
        rows = db.execute("SELECT * FROM ticks ORDER BY rowid").fetchall()
    return [(r[1], names[r[2]], *r[3:]) for r in rows]  # without the session; the node by name


def test_tick_blocks_store_the_same_rows_as_their_records(tmp_path):
    """The runtime's packed blocks and the records they stand for give identical rows, in the same order,
    also when a group runs both engines (c1 switches to its rules at 10 s and back at 20 s)."""
    g = small_graph(clusters=2)
    info = SessionInfo(graph=g, seed=3, backend="sim")
    sink = ListSink()
    with Recorder.create(tmp_path / "blocks.sqlite", info) as rec:
        simulate(g, SimBackend(), duration=30.0, seed=3, sink=Fanout(rec, sink),
                 switches=[Switch(10.0, "prescribed", "c1"), Switch(20.0, "cbla", "c1")])
    with Recorder.create(tmp_path / "records.sqlite", info) as rec:
        for record in sink.records:
            rec.tick(record)
    rows = _ticks(tmp_path / "blocks.sqlite")
    assert rows == _ticks(tmp_path / "records.sqlite")
    assert len(rows) == len(sink.records) > 0
    engines = {(row[0], row[1]): row[2] for row in rows}
    assert engines[(15.0, "c1.l0.light")] == "prescribed" and engines[(15.0, "c2.l0.light")] == "cbla"


def test_records_and_blocks_given_in_turn_are_stored_in_that_order(tmp_path):
    g = small_graph()
    sink = ListSink()
    simulate(g, SimBackend(), duration=3.0, seed=1, sink=sink)
    first, *rest = sink.records
    block = TickBlock.pack(5.0, BlockLayout(("c1.l0.light",), (len(first.sensors),), (0.0,), (1.0,)),
                           [0.5], [None], np.array(first.sensors), [ENGINE_CODES["prescribed"]])
    with Recorder.create(tmp_path / "mixed.sqlite", SessionInfo(graph=g, backend="sim")) as rec:
        rec.tick(first)
        rec.ticks(block)
        rec.tick(TickRecord(**{**first.__dict__, "time": 6.0}))
    assert [row[0] for row in _ticks(tmp_path / "mixed.sqlite")] == [first.time, 5.0, 6.0]


def test_a_fast_simulation_does_not_repeat_its_periodic_snapshots_within_the_wall_interval():
    """Every 10 s of run time, but not again within ``snapshot_wall`` wall seconds; the end always."""
    g = small_graph()
    rounds = {}
    for wall in (0.0, 1e9):
        times = []
        simulate(g, SimBackend(), duration=60.0, seed=1, snapshot=lambda t, states: times.append(t),
                 snapshot_every=10.0, snapshot_wall=wall)
        rounds[wall] = times
    # the start round (the new engines), every 10 s, the end
    assert rounds[0.0] == [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
    assert rounds[1e9] == [0.0, 10.0, 60.0]  # the start, the first periodic round, then only the one at the end
