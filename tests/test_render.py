"""The renderers: the Graphviz drawing, the terminal tables and report.md, on the office chair."""

from __future__ import annotations

import io
import json
import re
import xml.etree.ElementTree as ET
from typing import Any

import pytest
from rich.console import Console

import atsg
from atsg.model import Atsg, NodeKind, UnitOrigin
from atsg.render import graphviz, markdown, tables
from tests.corpus import EXAMPLES, built, load

EXPECTED: dict[str, Any] = json.loads((EXAMPLES / "office-chair/expected.json").read_text())
SVG = "{http://www.w3.org/2000/svg}"
MARKED = {UnitOrigin.REGROUPED.value, UnitOrigin.COUNT_ADDED.value}


def _nails(n: int, image: str = "all") -> Atsg:
    """Return the ATSG of one board nailed n times in one image: one holding hand with n edges."""
    c = atsg.parse_catalog({"product": "plank", "parts": {
        "board": {"role": "body", "rank": 2, "count": 1, "hand": "gripper"},
        "nail": {"role": "fastener", "rank": 1, "count": n, "hand": "hammer"}},
        "actions": [{"main": "*", "part": "nail", "motion": "nail"}]})
    return atsg.build(c, atsg.parse_detections({"images": [{"image": image, "detections": ["board"] + ["nail"] * n}]},
                                               c))


def _groups(svg: bytes, kind: str) -> list[ET.Element]:
    root = ET.fromstring(svg)
    return [g for g in root.iter(f"{SVG}g") if g.get("class", "").split()[:1] == [kind]]


def _title(g: ET.Element) -> str:
    title = g.find(f"{SVG}title")
    assert title is not None and title.text is not None
    return title.text


def _texts(g: ET.Element) -> list[str]:
    return [t.text or "" for t in g.iter(f"{SVG}text")]


# --- graphviz --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["office-chair", "office-chair-undetected"])
def test_svg_has_every_node_and_edge_and_one_cluster_per_image_with_units(name: str) -> None:
    graph = built(name)
    svg = graphviz.draw(graph, "svg")
    nodes = _groups(svg, "node")
    assert len(nodes) == len(graph.nodes)
    assert {g.get("id") for g in nodes} == {n.id for n in graph.nodes}
    assert len(_groups(svg, "edge")) == len(graph.edges)
    clusters = {_title(g): _texts(g) for g in _groups(svg, "cluster")}
    with_units = sorted({u.image for u in graph.units})
    assert with_units == [1, 2, 4, 5, 6]
    assert clusters == {f"cluster_{i}": [f"Image {i} (image-{i})"] for i in with_units}


@pytest.mark.parametrize("name", ["office-chair", "office-chair-undetected"])
def test_svg_node_colours_labels_and_marks(name: str) -> None:
    graph = built(name)
    by_id = {n.id: n for n in graph.nodes}
    for g in _groups(graphviz.draw(graph, "svg"), "node"):
        node = by_id[str(g.get("id"))]
        shapes = [e for e in g.iter() if e.tag in (f"{SVG}polygon", f"{SVG}ellipse", f"{SVG}path")]
        _, border, fill = graphviz.STYLES[node.kind]
        assert shapes[0].get("fill") == fill
        texts = _texts(g)
        assert texts[0] == node.name
        if node.origin in MARKED:
            assert shapes[0].get("stroke") == graphviz.MARK_COLOR
            assert node.origin in str(g.get("class")).split()
            assert texts[-1].startswith(f"({node.origin}")
        else:
            assert shapes[0].get("stroke") == border
        if node.kind is NodeKind.OBJECT and node.parts:
            assert ", ".join(texts[1:]).startswith(", ".join(f"{t} {n}" for t, n in node.parts))
        if node.origin == graphviz.HOLDING:
            assert node.kind is NodeKind.HAND and len(shapes) == 2  # the double border


def test_chair_marks_the_regrouped_caster_and_the_count_added_ones() -> None:
    regrouped = [n for n in built("office-chair").nodes if n.origin == "regrouped"]
    assert [(n.kind, n.name) for n in regrouped] == [(NodeKind.OBJECT, "caster"), (NodeKind.MOTION, "insert")]
    svg = graphviz.draw(built("office-chair"), "svg").decode()
    assert svg.count("(regrouped from image 5)") == 2
    assert "stroke-dasharray" in svg
    undetected = graphviz.draw(built("office-chair-undetected"), "svg").decode()
    assert undetected.count("(count&#45;added)") == 8  # 4 casters and their 4 motions
    for word in ("Legend", "object node", "motion node", "hand node", "regrouped", "count&#45;added"):
        assert word in svg


@pytest.mark.slow  # three Graphviz layouts
def test_drawing_is_deterministic_and_png_is_a_png() -> None:
    graph = built("office-chair")
    both = graphviz.drawings(graph)
    assert set(both) == {"svg", "png"}
    assert both["png"].startswith(b"\x89PNG\r\n\x1a\n")
    assert graphviz.draw(graph, "png") == both["png"]
    assert graphviz.draw(graph, "svg") == graphviz.draw(graph, "svg") == both["svg"]
    assert graphviz.dot_source(graph) == graphviz.dot_source(built("office-chair"))
    width, height = int.from_bytes(both["png"][16:20], "big"), int.from_bytes(both["png"][20:24], "big")
    assert 500 < width < 5000 and 500 < height < 5000


def test_draw_rejects_other_formats() -> None:
    with pytest.raises(ValueError, match="pdf"):
        graphviz.draw(built("office-chair"), "pdf")


def test_long_chains_keep_every_edge_but_route_the_holding_edges_after_layout() -> None:
    assert graphviz.deferred_edges(built("office-chair")) == []
    graph = _nails(45)  # 45 squared is over the single-pass budget
    later = graphviz.deferred_edges(graph)
    assert len(later) == 44 and {s for s, _ in later} == {"g1"}
    svg = graphviz.draw(graph, "svg")
    assert len(_groups(svg, "edge")) == len(graph.edges)
    assert len(_groups(svg, "node")) == len(graph.nodes)


def test_png_resolution_is_capped_for_huge_layouts() -> None:
    assert graphviz._png_dpi(1000, 1000) == 96
    tall = graphviz._png_dpi(500, 200_000)
    assert 200_000 / 72 * tall <= graphviz.MAX_PNG_SIDE + 1
    square = graphviz._png_dpi(30_000, 30_000)
    assert (30_000 / 72 * square) ** 2 <= graphviz.MAX_PNG_PIXELS * 1.001


def test_dot_source_escapes_quotes_and_backslashes() -> None:
    graph = _nails(2, image='say "hi" \\ bye')
    src = graphviz.dot_source(graph)
    assert 'label="Image 1 (say \\"hi\\" \\\\ bye)"' in src
    assert _groups(graphviz.draw(graph, "svg"), "cluster")


# --- tables ----------------------------------------------------------------------------------------

CHAIR_TABLES = """\
Table II: node configuration per image
+-------------+---------+--------------+--------------+------------+
|       Image | Name    | Object nodes | Motion nodes | Hand nodes |
+-------------+---------+--------------+--------------+------------+
|           1 | image-1 |           11 |            5 |          6 |
|           2 | image-2 |           11 |            5 |          6 |
|           3 | image-3 |            0 |            0 |          0 |
|           4 | image-4 |           11 |            5 |          6 |
|           5 | image-5 |            3 |            1 |          2 |
|           6 | image-6 |            3 |            1 |          2 |
+-------------+---------+--------------+--------------+------------+
| Entire ATSG |         |           35 |           17 |         19 |
+-------------+---------+--------------+--------------+------------+

Table III: complemented parts per image
+-------------+-----------+-----------+--------------+--------------+
|             |           |           | Total number | Total number |
|             | Part info | Part info | of each part | of each part |
|       Image |       Add |    Remove |          Add |       Remove |
+-------------+-----------+-----------+--------------+--------------+
|           1 |         0 |         0 |            0 |            0 |
|           2 |         4 |         1 |            0 |            1 |
|           3 |         9 |         2 |            0 |            0 |
|           4 |         0 |         0 |            0 |            0 |
|           5 |         0 |         4 |            0 |            1 |
|           6 |         9 |         7 |            0 |            0 |
+-------------+-----------+-----------+--------------+--------------+
| Entire ATSG |        22 |        14 |            0 |            2 |
+-------------+-----------+-----------+--------------+--------------+

office-chair: consistent; final product base: back_rest 1, base 1, caster 5, cylinder 1, screw 8, seat 1, seat_plate 1
"""


def _printed(graph: Atsg) -> str:
    buffer = io.StringIO()
    tables.print_tables(graph, Console(width=100, color_system=None, force_terminal=False, file=buffer))
    return buffer.getvalue()


def _figures(text: str) -> list[list[int]]:
    """Return the numbers of each body row of the tables in ``text``, the entire row as image 0."""
    rows = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if line.startswith("|") and (cells[0].isdigit() or cells[0] == tables.ENTIRE):
            # Table II has a name column (image-k, empty on the entire row); Table III has none.
            image = 0 if cells[0] == tables.ENTIRE else int(cells[0])
            rows.append([image, *(int(c) for c in cells[1:] if c.isdigit())])
    return rows


def test_chair_tables_exact_text() -> None:
    assert _printed(built("office-chair")) == CHAIR_TABLES


def test_chair_tables_hold_the_papers_figures() -> None:
    rows = _figures(CHAIR_TABLES)
    entire = [EXPECTED["entire_yolo"][c] for c in EXPECTED["stats_columns"][1:]]
    t2 = [r[:4] for r in EXPECTED["stats_yolo"]] + [[0, *entire[:3]]]
    t3 = [[r[0], *r[4:]] for r in EXPECTED["stats_yolo"]] + [[0, *entire[3:]]]
    assert rows == t2 + t3


def test_undetected_tables_count_four_added_casters_in_image_4() -> None:
    rows = _figures(_printed(built("office-chair-undetected")))
    assert rows[7 + 3] == [4, 0, 0, 4, 0]
    assert rows[-1][3:] == [4, 0]


def test_tables_print_names_verbatim_and_warnings() -> None:
    c = atsg.parse_catalog({"product": "two", "parts": {
        "a": {"role": "body", "rank": 3, "count": 1, "hand": "gripper"},
        "b": {"role": "body", "rank": 2, "count": 1, "hand": "gripper"},
        "screw": {"role": "fastener", "rank": 1, "count": 2, "hand": "driver"}},
        "actions": [{"main": "*", "part": "*", "motion": "fix"}]})
    m = atsg.parse_detections({"images": [{"image": "[bold]one[/bold]", "detections": ["a", "screw"]},
                                          {"image": "two", "detections": ["b", "screw"]}]}, c)
    graph = atsg.build(c, m)
    assert not graph.consistent and graph.warnings
    out = _printed(graph)
    assert "[bold]one[/bold]" in out
    assert "two: NOT consistent (see the warnings); final product b: b 1, screw 1" in out
    assert all(f"warning: {w}" in out for w in graph.warnings)
    assert not any(line.endswith(" ") for line in out.splitlines())


# --- report.md -------------------------------------------------------------------------------------


def _md_rows(columns: range) -> list[str]:
    names = EXPECTED["stats_columns"][1:]
    rows = [f"| {r[0]} | image-{r[0]} | " + " | ".join(str(r[i]) for i in columns) + " |"
            for r in EXPECTED["stats_yolo"]]
    entire = " | ".join(f"**{EXPECTED['entire_yolo'][names[i - 1]]}**" for i in columns)
    return [*rows, f"| **Entire ATSG** |  | {entire} |"]


def test_report_holds_both_tables_with_the_papers_figures() -> None:
    text = markdown.report(built("office-chair"))
    lines = text.splitlines()
    for block in (_md_rows(range(1, 4)), _md_rows(range(4, 8))):
        start = lines.index(block[0])
        assert lines[start:start + len(block)] == block
    assert "| Image | Name | Object nodes | Motion nodes | Hand nodes |" in lines
    assert ("| Image | Name | Part information: Add | Part information: Remove | Total number of each part: Add "
            "| Total number of each part: Remove |") in lines


@pytest.mark.parametrize("name", ["office-chair", "office-chair-undetected"])
def test_report_lists_units_corrections_and_provenance(name: str) -> None:
    graph = built(name)
    text = markdown.report(graph)
    assert text.startswith("# ATSG of office-chair\n\n**Consistent**")
    for u in graph.units:
        assert f"| {u.id} | {u.image} | {u.motion} | {u.main} <- {u.part} | {u.hand} | {u.origin.value} |" in text
        if u.origin is not UnitOrigin.DETECTED:
            assert f"| {u.origin.value} | {u.provenance} |" in text
    assert graph.corrections
    for c in graph.corrections:
        assert f"| {c.kind.value} | {c.type} | {c.image} | {c.instance} | {c.reason} |" in text
    assert "| base | 1 | 1 | ok |" in text and "| screw | 8 | 8 | ok |" in text


def test_report_part_information_details_and_catalog_column() -> None:
    catalog, _ = load("office-chair")
    text = markdown.report(built("office-chair"), catalog=catalog, picture="atsg.svg")
    assert "| 2 | image-2 | screw 4 | seat_plate 1 | - | screw 1 |" in text
    assert "| 6 | image-6 | screw 8, seat_plate 1 | back_rest 1, caster 5, cylinder 1 | - | - |" in text
    assert "![the ATSG of office-chair](atsg.svg)" in text
    assert "its parts against the catalog:" in text
    assert re.search(r"^## Warnings\n\nNone\.$", text, re.M)


def test_report_escapes_pipes_and_lists_every_unit_of_a_big_graph() -> None:
    graph = _nails(3, image="left|right")
    assert "| 1 | left\\|right |" in markdown.report(graph)
    big = markdown.report(_nails(3000))
    assert big.count("| nail <- nail |") == 0 and big.count("| board <- nail |") == 3000
