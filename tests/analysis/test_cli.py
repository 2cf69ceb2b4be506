"""`sculptor analyze / plot / export` through click's CliRunner."""

from __future__ import annotations

import csv
import io
import json
import sqlite3
import subprocess
import sys

import pytest
from click.testing import CliRunner

from sculptor.analysis.export import COLUMNS
from sculptor.cli import main
from sculptor.record import Recorder, SessionInfo


@pytest.fixture
def run():
    def invoke(*args):
        return CliRunner().invoke(main, [str(a) for a in args])
    return invoke


def test_analyze_json_for_a_trigger_window(run, small_log):
    result = run("analyze", small_log, "--trigger", "1s", "--window", "2s", "--format", "json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["from"] == 1.0 and data["to"] == 3.0
    assert data["total"] == pytest.approx((1.7 / 3 + 0.4) / 2)
    assert data["clusters"] == pytest.approx({"c1": (0.65 + 0.4) / 2, "c2": 0.4})


def test_analyze_csv_series_and_table(run, small_log):
    result = run("analyze", small_log, "--format", "csv")
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0] == ["time", "total", "c1", "c2"]
    assert [float(r[1]) for r in rows[1:]] == pytest.approx([0.55, 1.7 / 3, 0.4, 0.2], abs=1e-5)
    assert rows[1][3] == ""  # c2 has no level yet in the first bin
    table = run("analyze", small_log, "--from", "0", "--to", "4s")
    assert table.exit_code == 0 and "total activation (eq. 5.2)" in table.stdout and "0.4292" in table.stdout


def test_analyze_ratings_and_visitor(run, sample_log, tmp_path):
    ratings = tmp_path / "ratings.csv"
    ratings.write_text("time,rating,x,y\n31.2,1,6,8\n33.9,3,6,8\n36.0,2,6,8\n38.7,5,6,8\n40.1,4,6,8\n")
    result = run("analyze", sample_log, "--ratings", ratings, "--format", "json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert len(data["samples"]) == 5 and data["samples"][0]["rating"] == 1.0
    assert set(data["correlation"]) == {"average", "peak", "proximal_average", "proximal_peak"}


@pytest.mark.parametrize("args, message", [
    (["--trigger", "1", "--from", "0"], "either --trigger"),
    (["--bin", "fast"], "not a duration"),
    (["--visitor", "1"], "not a position"),
    (["--session", "7"], "has no session 7"),
    (["--bin", "0"], "bin width must be positive"),
    (["--nodes", "zz*"], "no nodes matching"),
    (["--trigger", "1s", "--window", "0s"], "'--window': the window after --trigger must be longer than zero"),
])
def test_analyze_bad_input_is_explained(run, small_log, args, message):
    result = run("analyze", small_log, *args)
    assert result.exit_code != 0 and message in result.output and "Traceback" not in result.output


def test_bad_ratings_file_names_the_line(run, sample_log, tmp_path):
    ratings = tmp_path / "r.csv"
    ratings.write_text("time,rating\n35,4\n36,lots\n")
    result = run("analyze", sample_log, "--ratings", ratings)
    assert result.exit_code == 1 and f"{ratings}:3:" in result.stderr


@pytest.mark.parametrize("trigger, message", [
    ("45s", "the window 45..75 s is outside session 1 (0..41 s)"),
    ("2000s", "the window 2000..2030 s is outside session 1 (0..41 s); choose a --trigger or --from/--to inside it"),
    ("20s", "the window 20..50 s runs past the end of session 1 (0..41 s)"),
])
def test_a_trigger_outside_the_session_is_explained(run, sample_log, trigger, message):
    result = run("analyze", sample_log, "--trigger", trigger)
    assert result.exit_code == 1 and message in result.stderr and result.stdout == ""


def test_a_rating_outside_the_session_names_the_line(run, sample_log, tmp_path):
    ratings = tmp_path / "r.csv"
    ratings.write_text("time,rating\n35,4\n5000,3\n")
    result = run("analyze", sample_log, "--ratings", ratings)
    assert result.exit_code == 1
    assert f"{ratings}:3: the sample at 5000 s is outside session 1 (0..41 s); choose a sample time inside it" \
        in result.stderr
    early = run("analyze", sample_log, "--sample", "10s")
    assert early.exit_code == 1 and "choose a sample time of 30 s or later" in early.stderr


@pytest.mark.parametrize("text, line, message", [
    ("time,rating\n35,4\n100,3,7\n", 3, "3 fields but the header names 2 (time, rating)"),
    ("time,rating,x,y\n35,4,1\n", 2, "3 fields but the header names 4"),
    ("time,rating,x,z\n35,4,1,1\n", 1, "the visitor columns must be x,y or x,y,z"),
])
def test_a_ratings_row_that_does_not_match_the_header_names_the_line(run, sample_log, tmp_path, text, line, message):
    ratings = tmp_path / "r.csv"
    ratings.write_text(text)
    result = run("analyze", sample_log, "--ratings", ratings)
    assert result.exit_code == 1 and f"{ratings}:{line}: {message}" in result.stderr


def test_a_floor_position_from_the_ratings_file_with_3d_nodes(run, tmp_path, make_tick):
    path = tmp_path / "raised.sqlite"
    graph = {"nodes": [{"name": "X", "cluster": "k", "position": [0, 0, 2.2]}]}
    with Recorder.create(path, SessionInfo(graph=graph)) as rec:
        for k in range(41):
            rec.tick(make_tick(float(k), "X", 0.5))
    ratings = tmp_path / "r.csv"
    ratings.write_text("time,rating,x,y\n35,4,3,4\n")
    result = run("analyze", path, "--ratings", ratings, "--format", "json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["samples"][0]["proximal_average"] == pytest.approx(0.5 / 5)
    flat = run("analyze", path, "--sample", "35s", "--visitor", "3,4", "--format", "json")
    assert json.loads(flat.stdout)["samples"][0]["proximal_average"] == pytest.approx(0.5 / 5)


def test_a_foreign_file_is_explained_on_stderr(run, tmp_path):
    path = tmp_path / "other.db"
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE t (x)")
    conn.commit()
    conn.close()
    before = path.read_bytes()
    for command in (["analyze", path], ["export", path], ["plot", path, "--kind", "activation", "-o", tmp_path / "p.png"]):
        result = run(*command)
        assert result.exit_code == 1 and "another program" in result.stderr and result.stdout == ""
    assert path.read_bytes() == before


def test_export_csv_one_row_per_tick(run, small_log, tmp_path):
    out = tmp_path / "ticks.csv"
    result = run("export", small_log, "--format", "csv", "-o", out)
    assert result.exit_code == 0 and "exported 10 tick rows" in result.stderr
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0])[:14] == list(COLUMNS)[:14] == [
        "session", "time", "node", "cluster", "engine", "output", "prediction_error", "action_value", "region",
        "regions", "epsilon", "explored", "m_max", "idle"]
    assert len(rows) == 10
    first = rows[0]
    assert (first["session"], first["node"], first["cluster"], first["engine"]) == ("1", "c1.a", "c1", "cbla")
    assert float(first["output"]) == 0.2 and float(first["prediction_error"]) == 0.1
    assert (first["sensors"], first["prediction"]) == ("[0.5]", "[0.5]")  # blobs printed as schema 2's JSON text
    stdout = run("export", small_log)
    assert stdout.stdout.count("\n") == 11


def test_a_refused_log_leaves_no_export_file(run, small_log, tmp_path, make_tick):
    foreign = tmp_path / "other.db"
    conn = sqlite3.connect(foreign)
    conn.execute("CREATE TABLE t (x)")
    conn.commit()
    conn.close()
    damaged = _damaged_log(tmp_path / "damaged.sqlite", make_tick)
    for args, message in [([foreign], "another program"), ([small_log, "--session", "7"], "has no session 7"),
                          ([damaged], "is damaged"), ([tmp_path / "missing.sqlite"], "missing.sqlite")]:
        out = tmp_path / "out.csv"
        result = run("export", *args, "-o", out)
        assert result.exit_code == 1 and message in result.stderr, result.output
        assert not out.exists(), args


def test_plot_writes_a_png(run, small_log, tmp_path):
    out = tmp_path / "act.png"
    result = run("plot", small_log, "--kind", "activation", "-o", out)
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = run("plot", small_log, "--kind", "action", "--node", "nope", "-o", out)
    assert bad.exit_code == 1 and "no node 'nope'" in bad.stderr


def _damaged_log(path, make_tick):
    """A real log of 3,000 ticks with every third page's header scribbled over."""
    with Recorder.create(path, SessionInfo()) as rec:
        for i in range(3000):
            rec.tick(make_tick(i * 0.1, f"c{i % 4}.n{i % 15}", (i % 10) / 10))
    data = bytearray(path.read_bytes())
    for p in range(2, len(data) // 4096 - 1, 3):
        data[p * 4096 : p * 4096 + 64] = bytes(range(64))
    path.write_bytes(bytes(data))
    return path


def test_a_corrupted_log_is_explained_and_left_alone(run, tmp_path, make_tick):
    path = _damaged_log(tmp_path / "run.sqlite", make_tick)
    data = path.read_bytes()
    for command in (["analyze", path], ["export", path], ["plot", path, "--kind", "action", "-o", tmp_path / "p.png"]):
        result = run(*command)
        assert result.exit_code == 1 and "is damaged" in result.stderr and "Traceback" not in result.output
    assert path.read_bytes() == data


def test_export_into_a_closed_pipe_stops_quietly(tmp_path, make_tick):
    """`sculptor export log | head -1`: status 141 as for cat, no traceback, no error line."""
    path = tmp_path / "long.sqlite"
    with Recorder.create(path, SessionInfo()) as rec:
        for k in range(5000):  # ~0.5 MB of CSV, far more than a pipe holds
            rec.tick(make_tick(k * 0.05, "n", 0.5))
    proc = subprocess.Popen([sys.executable, "-c", "from sculptor.cli import main; main()", "export", str(path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout.readline().startswith(b"session,time,node")
    proc.stdout.close()
    stderr = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141
    assert "Traceback" not in stderr and "error" not in stderr, stderr
