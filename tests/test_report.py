"""The HTML report without a browser: self-contained, faithful to the ATSG and the plan it shows, and
never stopped by a plan.json it cannot read. The browser tests are in test_report_browser.py."""

from __future__ import annotations

import dataclasses
import json
import re
import struct
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from atsg.cli import app
from atsg.io import atsg_json
from atsg.io.run_folder import find_images
from atsg.model import Atsg, NodeKind
from atsg.plan.timeline import Lane, Plan
from atsg.report import html as report_html
from atsg.report import render
from atsg.report.layout import layout, part_totals
from atsg.report.manual import manual_view, picture
from atsg.report.plan import plan_view
from tests.corpus import CORPUS, built
from tests.test_report_fixtures import fixture_plan, pictures, plan_fixture, png, synthetic_graph

runner = CliRunner()


def script(page: str, ident: str) -> Any:
    m = re.search(rf'<script type="application/json" id="{ident}">(.*?)</script>', page, re.S)
    assert m is not None, ident
    return json.loads(m.group(1))


def header_count(page: str, ident: str) -> int:
    m = re.search(rf'<b id="{ident}">([\d,]+)</b>', page)
    assert m is not None, ident
    return int(m.group(1).replace(",", ""))


@pytest.fixture(scope="module")
def chair() -> Atsg:
    return built("office-chair")


@pytest.fixture(scope="module")
def chair_page(chair: Atsg) -> str:
    return render(chair, fixture_plan(chair))


def test_the_page_is_self_contained(chair: Atsg) -> None:
    graph = synthetic_graph(30)
    for page in (render(chair, fixture_plan(chair)), render(graph, fixture_plan(graph), pictures(graph))):
        assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", page, re.I)
        assert not re.search(r"<script[^>]*\ssrc=|<link\b|<iframe\b|@import|url\(\s*['\"]?(?:https?:)?//", page, re.I)
        assert "fetch(" not in page and "XMLHttpRequest" not in page
        assert "svgPanZoom" in page  # the vendored library is inlined


def test_the_header_counts_match_the_graph(chair: Atsg, chair_page: str) -> None:
    kinds = {k: sum(1 for n in chair.nodes if n.kind is k) for k in NodeKind}
    assert header_count(chair_page, "count-nodes") == len(chair.nodes) == 71
    assert header_count(chair_page, "count-units") == len(chair.units) == 17
    assert header_count(chair_page, "count-images") == len(chair.images) == 6
    assert header_count(chair_page, "count-object") == kinds[NodeKind.OBJECT] == 35
    assert header_count(chair_page, "count-motion") == kinds[NodeKind.MOTION] == 17
    assert header_count(chair_page, "count-hand") == kinds[NodeKind.HAND] == 19
    data = script(chair_page, "atsg-data")
    assert set(data["nodes"]) == {n.id for n in chair.nodes}
    assert [u["id"] for u in data["units"]] == [u.id for u in chair.units]


def test_every_node_is_drawn_once_for_real(chair: Atsg, chair_page: str) -> None:
    bands = script(chair_page, "atsg-bands")
    real = [m for markup in bands.values() for m in re.findall(r"id='n-([^']+)'", markup)]
    assert sorted(real) == sorted(n.id for n in chair.nodes)
    proxies = [m for markup in bands.values() for m in re.findall(r"data-ref='([^']+)'", markup)]
    assert set(proxies) <= {n.id for n in chair.nodes}
    assert len(re.findall(r'<g class="band"', chair_page)) == len(chair.images)


def test_every_unit_is_drawn_inside_one_band_with_its_five_edges(chair: Atsg) -> None:
    lay = layout(chair)
    edges = {(e.source, e.target) for b in lay.bands for e in b.edges}
    assert edges == set(chair.edges)
    for band in lay.bands:
        spots = [(round(p.x), round(p.y)) for p in band.places]
        assert len(spots) == len(set(spots)), f"two nodes overlap in band {band.image}"
        assert {u.image for u in chair.units if u.id in band.units} <= {band.image}
    assert lay.extra == ()


def test_part_totals_agree_with_the_nodes_child_parts(chair: Atsg) -> None:
    totals = part_totals(chair)
    for n in chair.nodes:
        if n.kind is NodeKind.OBJECT:
            assert totals[n.id] == sum(c for _, c in n.parts), n.id


def test_the_outputs_child_parts_are_left_for_the_page_to_derive(chair: Atsg, chair_page: str) -> None:
    data = script(chair_page, "atsg-data")
    outputs = {u.output for u in chair.units}
    for n in chair.nodes:
        if n.kind is NodeKind.OBJECT:
            assert ("p" in data["nodes"][n.id]) == (n.id not in outputs)
    # what the page derives: main input's parts + the joined input + its parts
    nodes = {n.id: n for n in chair.nodes}
    for u in chair.units:
        want: dict[str, int] = dict(nodes[u.main_input].parts)
        for t, c in (*nodes[u.part_input].parts, (nodes[u.part_input].name, 1)):
            want[t] = want.get(t, 0) + c
        assert dict(nodes[u.output].parts) == want


def test_tables_ii_and_iii_show_the_papers_figures(chair_page: str) -> None:
    for key, value in (("object_nodes", 35), ("motion_nodes", 17), ("hand_nodes", 19)):
        assert f'<td id="t2-{key}">{value}</td>' in chair_page
    iii = chair_page[chair_page.index('<table id="table-iii"'):]
    entire = re.search(r'<tr class="entire">(.*?)</tr>', iii, re.S)
    assert entire is not None
    assert re.findall(r'<td class="\w+">(\d+)', entire.group(1)) == ["22", "14", "0", "2"]


def test_detections_are_marked_with_what_the_atsg_made_of_them(chair: Atsg) -> None:
    view = {im["image"]: im for im in manual_view(chair)}
    marks = {im: [(d["label"], d["mark"]) for d in v["dets"]] for im, v in view.items()}
    assert ("caster", "regrouped") in marks[5]
    assert ("cylinder", "removed") in marks[5]
    assert ("screw", "removed") in marks[2]
    assert marks[2][0] == ("seat", "present") and marks[2][1] == ("seat_plate", "held")
    regrouped = next(d for d in view[5]["dets"] if d["mark"] == "regrouped")
    assert regrouped["node"] == "o31"
    nodes = {n.id: n for n in chair.nodes}
    for im in view.values():
        for d in im["dets"]:
            if d["mark"] in ("new", "present", "held", "regrouped"):
                assert d["node"] in nodes and nodes[d["node"]].kind is NodeKind.OBJECT
    present6 = [d for d in view[6]["dets"] if d["mark"] == "present"]
    assert {nodes[d["node"]].name for d in present6} == {"base", "seat"}
    assert view[3]["inherited"] == {"back_rest": 1, "screw": 8}


def test_count_added_parts_are_listed_and_badged() -> None:
    graph = built("office-chair-undetected")
    view = {im["image"]: im for im in manual_view(graph)}
    assert [a["type"] for a in view[4]["added"]] == ["caster"] * 4
    page = render(graph)
    bands = "".join(script(page, "atsg-bands").values())
    assert len(re.findall(r"class='nd k[om] ma'", bands)) == 8  # 4 casters and their 4 motions


def test_a_regrouped_unit_is_badged(chair_page: str) -> None:
    bands = "".join(script(chair_page, "atsg-bands").values())
    assert len(re.findall(r"class='nd k[om] mr'", bands)) == 2  # the fifth caster and its motion


# --- plan.json, as the planner's reader reads it -------------------------------------------------------


def test_the_plan_fixture_reads_into_lanes_linked_to_units(chair: Atsg) -> None:
    view = plan_view(fixture_plan(chair), frozenset(u.id for u in chair.units))
    assert view is not None
    assert [lane.arm for lane in view.lanes] == ["left", "right"]
    assert all(s.unit is not None for lane in view.lanes for s in lane.steps)
    assert view.tools == ("gripper", "wrench")
    assert view.makespan == max(s.end for lane in view.lanes for s in lane.steps)
    assert any(s.label == "screw" for lane in view.lanes for s in lane.steps)  # a motion shows its own name
    assert view.summary[:5] == (("product", "office-chair"), ("cell", "dual-arm"), ("holding", "fixture"),
                                ("scheduler", "fixture"), ("makespan", f"{view.makespan:g}"))
    assert ("tool_changes", "left 0, right 0") in view.summary and not any(k == "optimal" for k, _ in view.summary)


def test_steps_of_units_the_atsg_does_not_have_link_to_none(chair: Atsg) -> None:
    view = plan_view(fixture_plan(chair), frozenset({"u1"}))
    assert view is not None
    assert {s.unit for lane in view.lanes for s in lane.steps} == {"u1", None}


def test_a_plan_without_steps_is_left_out(chair: Atsg) -> None:
    empty = dataclasses.replace(fixture_plan(chair), lanes=(Lane("left", "gripper", ()),))
    assert plan_view(empty, frozenset()) is None
    page = render(chair, empty)
    assert 'id="no-plan"' in page and "holds no timeline" in page


@pytest.mark.parametrize("text, fault", [
    ('{"arms": {"left": [{"kind": "pick", "start": 0, "end": 2}]}}', "not a plan.json: no 'schema' field"),
    ('{"schema": "atsg-plan/0"}', "schema 'atsg-plan/0' is not 'atsg-plan/1'"),
    ('{"schema": "atsg-plan/1", "arms": []}', "not a plan.json: missing field 'metrics'"),
])
def test_a_plan_json_of_another_shape_is_named_on_the_page(tmp_path: Path, text: str, fault: str) -> None:
    build_chair(tmp_path / "run")
    (tmp_path / "run/plan.json").write_text(text)
    assert runner.invoke(app, ["report", str(tmp_path / "run")]).exit_code == 0
    page = (tmp_path / "run/report.html").read_text(encoding="utf-8")
    assert f'id="no-plan">{tmp_path / "run/plan.json"}: {fault}'.replace("'", "&#x27;") in page


def test_the_planners_own_plan_json_reads(chair: Atsg) -> None:
    import yaml

    from atsg.plan import make_plan, parse_cell, plan_json

    cell = Path(__file__).resolve().parents[1] / "src/atsg/plan/cells/dual-arm.yaml"
    plan: Plan = plan_json.load(plan_json.dump(make_plan(chair, parse_cell(yaml.safe_load(cell.read_text())), "list")))
    view = plan_view(plan, frozenset(u.id for u in chair.units))
    assert view is not None and len(view.lanes) == 2
    linked = {s.unit for lane in view.lanes for s in lane.steps}
    assert linked == {u.id for u in chair.units}


# --- images -------------------------------------------------------------------------------------------


def test_pictures_are_data_uris_with_their_size() -> None:
    p = picture(png(40, 30, []))
    assert p.uri.startswith("data:image/png;base64,") and (p.width, p.height) == (40, 30)
    jpeg = b"\xff\xd8" + b"\xff\xe0" + struct.pack(">H", 4) + b"JF" + b"\xff\xc0" + struct.pack(">HBHH", 11, 8, 30, 40)
    q = picture(jpeg + b"\x00" * 8)
    assert q.uri.startswith("data:image/jpeg;base64,") and (q.width, q.height) == (40, 30)


def test_images_are_embedded_by_name() -> None:
    graph = synthetic_graph(30)
    pics = pictures(graph)
    page = render(graph, None, {**pics, "not-an-image": b"x"})
    assert len(re.findall(r'<script type="text/plain" id="img-\d+">data:image/png;base64,', page)) == 30
    assert script(page, "atsg-data")["pictures"]["1"] == [480, 360]


def test_find_images_matches_names_then_order(tmp_path: Path) -> None:
    (tmp_path / "step-1.png").write_bytes(b"a")
    (tmp_path / "step-2.png").write_bytes(b"b")
    (tmp_path / "step-1-overlay.png").write_bytes(b"o")
    assert find_images(tmp_path, ["step-1", "step-2"]) == {"step-1": b"a", "step-2": b"b"}
    assert find_images(tmp_path, ["a", "b"]) == {"a": b"a", "b": b"b"}  # no name matches: natural order
    assert find_images(tmp_path, ["a", "b", "c"]) == {}
    assert find_images(tmp_path / "missing", ["a"]) == {}
    other = tmp_path / "o"
    other.mkdir()
    for n in (10, 2, 1):
        (other / f"page-{n}.png").write_bytes(str(n).encode())
    assert list(find_images(other, ["x", "y", "z"]).values()) == [b"1", b"2", b"10"]


def test_over_the_draw_limit_the_graph_is_left_out(chair: Atsg, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(report_html, "DRAW_LIMIT", 10)
    page = render(chair)
    assert 'id="not-drawn"' in page and '<svg id="graph"' not in page
    assert header_count(page, "count-nodes") == 71


def test_text_is_escaped(chair: Atsg) -> None:
    evil = dataclasses.replace(chair, product="<script>x</script>", warnings=("a </script><b>warning</b>",))
    page = render(evil)
    assert "<script>x</script>" not in page and "<b>warning</b>" not in page
    assert "&lt;script&gt;x&lt;/script&gt;" in page


# --- the command line ---------------------------------------------------------------------------------


def build_chair(out: Path) -> None:
    ex = CORPUS["office-chair"]
    # No --no-render: it would skip report.html with the drawings.
    result = runner.invoke(app, ["build", "--catalog", str(ex.catalog), "--detections", str(ex.detections),
                                 "--out", str(out)])
    assert result.exit_code == 0, result.output


def test_build_writes_the_report(tmp_path: Path) -> None:
    build_chair(tmp_path / "run")
    page = (tmp_path / "run/report.html").read_text(encoding="utf-8")
    assert header_count(page, "count-nodes") == len(atsg_json.read(tmp_path / "run/atsg.json").nodes)


def test_report_command_adds_the_plan_and_the_images(tmp_path: Path, chair: Atsg) -> None:
    run = tmp_path / "run"
    build_chair(run)
    (run / "plan.json").write_text(json.dumps(plan_fixture(chair)))
    (run / "images").mkdir()
    for im in chair.images:
        (run / "images" / f"{im.name}.png").write_bytes(png(60, 40, []))
    result = runner.invoke(app, ["report", str(run)])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == str(run / "report.html")
    page = (run / "report.html").read_text(encoding="utf-8")
    assert script(page, "atsg-plan")["gantt"].startswith("<svg id='gantt'")
    assert len(re.findall(r'id="img-\d+"', page)) == 6
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging folder left behind


def test_report_command_takes_the_atsg_json_path_too(tmp_path: Path) -> None:
    build_chair(tmp_path / "run")
    (tmp_path / "run/report.html").unlink()
    assert runner.invoke(app, ["report", str(tmp_path / "run/atsg.json")]).exit_code == 0
    assert (tmp_path / "run/report.html").is_file()


def test_a_broken_plan_json_is_named_on_the_page_not_fatal(tmp_path: Path) -> None:
    build_chair(tmp_path / "run")
    (tmp_path / "run/plan.json").write_text("{not json")
    assert runner.invoke(app, ["report", str(tmp_path / "run")]).exit_code == 0
    page = (tmp_path / "run/report.html").read_text(encoding="utf-8")
    assert re.search(r'id="no-plan">[^<]*plan\.json: not valid JSON', page)


@pytest.mark.parametrize("what", ["no folder", "no atsg.json", "bad atsg.json"])
def test_report_of_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path: Path, what: str) -> None:
    run = tmp_path / "run"
    if what != "no folder":
        run.mkdir()
    if what == "bad atsg.json":
        (run / "atsg.json").write_text('{"schema": "atsg/0"}')
    result = runner.invoke(app, ["report", str(run)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and str(run) in lines[0], result.stderr
    assert not (run / "report.html").exists()
