"""`sculptor graph`: clusters, shared sensors and links are visible."""

from __future__ import annotations

import json
import re
import shutil
import struct
import subprocess
from pathlib import Path

from click.testing import CliRunner

from sculptor.cli import main
from sculptor.lang import compile_file
from sculptor.lang.dot import render, to_dot
from tests.conftest import require

EXAMPLES = Path(__file__).parents[2] / "examples"


def test_testbed_dot_groups_by_cluster_and_draws_every_link():
    graph = compile_file(str(EXAMPLES / "testbed.sculpt")).graph
    dot = to_dot(graph)
    assert re.findall(r'subgraph "cluster_(c\d)"', dot) == ["c1", "c2", "c3", "c4"]
    assert len(re.findall(r'"node:[^"]+" -> "node:[^"]+" \[color=blue', dot)) == len(graph.links) == 111
    for node in graph.nodes:
        assert f'"node:{node.name}" [shape=box' in dot


def test_a_shared_sensor_is_drawn_once_with_an_edge_to_each_reader():
    graph = compile_file(str(EXAMPLES / "multi_node.sculpt")).graph
    readers = [n.name for n in graph.nodes if "ir" in n.inputs]
    assert len(readers) == 4
    dot = to_dot(graph)
    assert dot.count('"ir" [shape=ellipse') == 1
    for name in readers:
        assert f'"ir" -> "node:{name}"' in dot


def test_svg_is_rendered_by_graphviz(tmp_path):
    require("dot")
    out = tmp_path / "g.svg"
    result = CliRunner().invoke(main, ["graph", str(EXAMPLES / "multi_node.sculpt"), "--format", "svg", "-o", str(out)])
    assert result.exit_code == 0, result.output
    svg = out.read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    assert "fin0.node" in svg


def test_png_is_a_real_png(tmp_path):
    require("dot")
    out = tmp_path / "g.png"
    result = CliRunner().invoke(main, ["graph", str(EXAMPLES / "single_light.sculpt"), "--format", "png", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_missing_graphviz_is_explained(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # a PATH on which there is no `dot`
    result = CliRunner().invoke(main, ["graph", str(EXAMPLES / "single_light.sculpt"), "--format", "svg",
                                       "-o", str(tmp_path / "x.svg")])
    assert result.exit_code == 1
    assert "Graphviz" in result.output and "apt-get install graphviz" in result.output


def test_dot_to_stdout_needs_nothing_installed(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    result = CliRunner().invoke(main, ["graph", str(EXAMPLES / "single_light.sculpt")])
    assert result.exit_code == 0
    assert result.output.startswith("digraph")


def test_the_output_extension_chooses_the_format_when_none_is_given(tmp_path):
    """`-o g.png` alone used to get DOT text under a .png name."""
    require("dot")
    for name, start in [("g.png", b"\x89PNG\r\n\x1a\n"), ("g.svg", b"<?xml"), ("g.gv", b"digraph"), ("g.txt", b"digraph")]:
        out = tmp_path / name
        result = CliRunner().invoke(main, ["graph", str(EXAMPLES / "single_light.sculpt"), "-o", str(out)])
        assert result.exit_code == 0, result.output
        assert out.read_bytes().lstrip().startswith(start), name


def test_a_format_that_contradicts_the_extension_is_refused(tmp_path):
    out = tmp_path / "g.png"
    result = CliRunner().invoke(main, ["graph", str(EXAMPLES / "single_light.sculpt"), "--format", "svg", "-o", str(out)])
    assert result.exit_code == 2 and "names a .png file but --format is svg" in result.output
    assert not out.exists()


def test_the_testbed_png_is_a_landscape_row_not_a_column():
    """It was a 779 x 4656 px column (width/height 0.17): four clusters stacked, unreadable on a screen or a page."""
    require("dot")
    png = render(compile_file(str(EXAMPLES / "testbed.sculpt")).graph, "png")
    width, height = struct.unpack(">II", png[16:24])  # the IHDR chunk
    assert 1.2 <= width / height <= 3.0, (width, height)
    assert max(width, height) <= 3500


def test_the_clusters_stand_left_to_right_in_declaration_order():
    require("dot")
    dot = to_dot(compile_file(str(EXAMPLES / "testbed.sculpt")).graph)
    layout = json.loads(subprocess.run([shutil.which("dot"), "-Tjson"], input=dot.encode(), capture_output=True,
                                       check=True).stdout)
    boxes = {o["name"]: [float(v) for v in o["bb"].split(",")] for o in layout["objects"]
             if o["name"].startswith("cluster_c")}
    spans = [boxes[f"cluster_c{i}"] for i in range(1, 5)]  # x0, y0, x1, y1
    assert all(a[2] < b[0] for a, b in zip(spans, spans[1:])), spans


def _legend(dot: str) -> str:
    return re.search(r'subgraph "cluster_legend" \{(.*?)\n  \}', dot, re.S).group(1)


def test_the_legend_names_each_shape_and_edge_colour_the_drawing_uses():
    legend = _legend(to_dot(compile_file(str(EXAMPLES / "testbed.sculpt")).graph))
    assert re.search(r'"legend:sensor" -> "legend:node" \[color=gray40, label="reads"', legend)
    assert re.search(r'"legend:node" -> "legend:actuator" \[color=black, label="writes', legend)
    assert re.search(r'"legend:source" -> "legend:node" \[color=blue, [^]]*label="link', legend)
    for shape in ("ellipse", "box", "octagon"):
        assert f"shape={shape}" in legend
    # a sculpture without links gets no entry for them
    assert "color=blue" not in _legend(to_dot(compile_file(str(EXAMPLES / "multi_node.sculpt")).graph))


def test_names_inside_a_cluster_box_drop_the_prefix_its_title_carries():
    dot = to_dot(compile_file(str(EXAMPLES / "testbed.sculpt")).graph)
    assert '"node:c3.f2.hf_l" [shape=box, style=rounded, label="f2.hf_l\\nhalf_fin, 5 s, cbla+prescribed"]' in dot
    assert '"c3.f2.ir_s" [shape=ellipse, fontsize=10, label="f2.ir_s"]' in dot
