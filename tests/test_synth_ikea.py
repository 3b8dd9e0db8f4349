"""The ``ikea`` layout of ``atsg synth``: pages in the style of flat-pack manuals, and their truth (the
generator's truth.json and manual.json in the real manuals' truth schema)."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import atsg
from atsg.cli import app
from atsg.cli.synth_cmd import LAYOUT_NAMES
from atsg.synth import LAYOUTS, truth_json, truth_manual
from atsg.synth.ikea import DECOY, synthesize_ikea
from atsg.synth.ikea_truth import manual_truth
from atsg.synth.manual import SynthManual
from atsg.synth.writer import manual_files, read_product

REAL = Path(__file__).resolve().parents[2] / "shared" / "real-manuals"


@cache
def manual(name: str = "trestle-stool", seed: int = 0, dpi: int = 80, text: bool | None = None) -> SynthManual:
    return synthesize_ikea(read_product(name), seed=seed, dpi=dpi, text_layer=text)


def inside(box: Any, outer: Any, slack: float = 0.5) -> bool:
    return bool(outer[0] - slack <= box[0] <= box[2] <= outer[2] + slack
                and outer[1] - slack <= box[1] <= box[3] <= outer[3] + slack)


@pytest.mark.parametrize(("name", "seed"), [("trestle-stool", 0), ("trestle-stool", 1), ("stool", 2),
                                            ("bookshelf", 3), ("side-table", 4)])
def test_truth_boxes_lie_inside_their_images_and_pages(name: str, seed: int) -> None:
    m = manual(name, seed)
    for im in truth_json(m)["images"]:
        page = m.pages[im["page"] - 1]
        x1, y1, x2, y2 = im["region"]
        assert inside((x1, y1, x2, y2), (0, 0, page.width, page.height))
        for o in im["objects"]:
            assert inside(o["box"], (0, 0, x2 - x1, y2 - y1)), (im["image"], o)
    truth = manual_truth(m)
    for s in truth["steps"]:
        region = s["region"]
        assert inside(region, (0, 0, *m.pages[s["page"] - 1].size))
        assert inside(s["number_box"], region)
        for c in s["callouts"]:
            assert inside(c["box"], region) and inside(c["part_box"], region)
            assert all(inside(c[k], region) for k in ("count_box", "article_box") if c[k] is not None)
        if s["repeat"]:
            assert inside(s["repeat_box"], region)


def test_a_step_number_and_its_repeat_mark_are_ink_where_the_truth_says() -> None:
    m = manual()
    for s in m.record.steps if m.record else ():
        page = np.asarray(m.pages[s.page - 1])
        for box in (s.number_box, s.repeat_box):
            if box is not None:
                x1, y1, x2, y2 = (round(v) for v in box)
                assert (page[y1:y2, x1:x2] < 128).mean() > 0.1, (s.number, box)


def test_the_inventory_draws_the_hardware_only_with_the_catalogs_counts_and_articles() -> None:
    m = manual()
    assert m.record is not None
    truth = manual_truth(m)
    hardware = {p.name: p.count for p in m.catalog.parts if p.is_fastener}
    items = [it for it in m.record.inventory if it.type is not None]
    assert {it.type: it.count for it in items} == hardware
    assert {it.type: it.article for it in items} == m.record.articles
    assert len(set(m.record.articles.values())) == len(hardware)
    assert all(len(a) == 6 and a.isdigit() for a in m.record.articles.values())
    (inv,) = [pk.page for pk in m.record.pages if pk.kind == "inventory"]
    assert [(e["count"], e["article"]) for e in truth["inventory"]] == [(it.count, it.article) for it in
                                                                       m.record.inventory]
    assert all(e["page"] == inv for e in truth["inventory"])
    # Bodies are not in it: they first appear in the steps.
    bodies = {p.name for p in m.catalog.parts if not p.is_fastener}
    assert not bodies & {it.type for it in items}
    assert {b["name"] for b in truth["bodies"]} == bodies and all(b["first_step"] for b in truth["bodies"])


@pytest.mark.slow
def test_the_text_layer_prints_the_inventorys_counts_and_articles_where_they_are_drawn() -> None:
    pdfium = pytest.importorskip("pypdfium2")
    m = manual(seed=2, dpi=100, text=True)
    assert m.record is not None and m.record.text_layer
    doc = pdfium.PdfDocument(manual_files(m)["manual.pdf"])
    scale = 72 / m.dpi
    for it in m.record.inventory:
        page = doc[it.page - 1]
        height = page.get_height()
        text = page.get_textpage()
        for want, (x1, y1, x2, y2) in ((f"{it.count}x", it.count_box), (it.article, it.article_box)):
            got = text.get_text_bounded(x1 * scale - 2, height - y2 * scale - 2, x2 * scale + 2,
                                        height - y1 * scale + 2)
            assert got.replace("\r", "").replace("\n", "").strip() == want, (it, got)
    # The decoy lies outside the page box, on every page.
    for i in range(len(doc)):
        assert DECOY in doc[i].get_textpage().get_text_range()
        left = doc[i].get_textpage().get_text_bounded(0, 0, doc[i].get_width(), doc[i].get_height())
        assert DECOY not in left


def test_without_a_text_layer_the_pdf_holds_no_text() -> None:
    pdfium = pytest.importorskip("pypdfium2")
    m = manual(seed=0, text=False)
    doc = pdfium.PdfDocument(manual_files(m)["manual.pdf"])
    assert all(doc[i].get_textpage().get_text_range() == "" for i in range(len(doc)))


@pytest.mark.slow
def test_the_same_seed_draws_the_same_manual_and_another_seed_does_not() -> None:
    a, b = manual(seed=5), synthesize_ikea(read_product("trestle-stool"), seed=5, dpi=80)
    assert all(np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(a.pages, b.pages, strict=True))
    assert manual_truth(a) == manual_truth(b) and truth_json(a) == truth_json(b)
    assert manual_files(a)["manual.pdf"] == manual_files(b)["manual.pdf"]
    c = manual(seed=6)
    assert len(c.pages) != len(a.pages) or any(
        not np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(a.pages, c.pages, strict=True))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_true_detections_of_a_manual_with_repeats_build_the_true_atsg(seed: int) -> None:
    m = manual(seed=seed)
    steps = [im for im in truth_manual(m).images if im.kind == "step"]
    assert [im.repeat for im in steps] == [2, 2, 1, 2, 1]
    assert [im.step for im in steps] == [1, 2, 3, 4, 5]
    g = atsg.build(m.catalog, truth_manual(m))
    assert g.consistent and not g.corrections, g.warnings
    assert [(u.image, u.motion, u.main, u.part) for u in g.units] == list(m.units)
    assert sum(u.origin.value == "repeated" for u in g.units) == 4 + 3 + 2


def test_the_side_tables_legs_go_on_one_side_then_the_other() -> None:
    m = manual("side-table", 1)
    steps = [im for im in truth_manual(m).images if im.kind == "step"]
    assert [im.repeat for im in steps] == [1, 2, 1, 1]
    g = atsg.build(m.catalog, truth_manual(m))
    assert [(u.image, u.main, u.part, u.origin.value) for u in g.units if u.image == 2] == [
        (2, "top", "leg", "detected")] * 2 + [(2, "top", "leg", "repeated")] * 2
    assert [(u.image, u.motion, u.main, u.part) for u in g.units] == list(m.units) and g.consistent
    assert manual_truth(m)["steps"][1]["joins"] == [{"main": "top", "part": "leg", "count": 2, "motion": "screw"}]


def test_the_truth_lists_one_copys_joins_and_the_final_product_by_article() -> None:
    m = manual()
    truth = manual_truth(m)
    art = m.record.articles if m.record else {}
    first = truth["steps"][0]
    assert first["repeat"] == 2
    assert first["joins"] == [{"main": "rail", "part": "leg", "count": 2, "motion": "insert"},
                              {"main": "rail", "part": f"a{art['screw']}", "count": 2, "motion": "screw"}]
    assert [c["count"] for c in first["callouts"]] == [2]
    assert truth["steps"][-1]["joins"] == [] and truth["steps"][-1]["action"] == "turn"
    assert truth["final"] == {"main": "seat", "parts": {"seat": 1, "rail": 2, "leg": 4, "brace": 2,
                                                       f"a{art['screw']}": 4, f"a{art['dowel']}": 4,
                                                       f"a{art['bolt']}": 4, f"a{art['glide']}": 4}}
    kinds = [pk["kind"] for pk in truth["page_kinds"]]
    assert kinds[0] == "cover" and "inventory" in kinds and kinds[-1] == "steps"
    assert {"tools", "info"} <= {k for pk in truth["page_kinds"] for k in (pk["kind"], *pk.get("also", []))}


@pytest.mark.skipif(not REAL.is_dir(), reason="../shared/real-manuals is not here")
def test_manual_json_is_in_the_schema_of_the_real_manuals_truth() -> None:
    real = json.loads((REAL / "Table-lack.json").read_text())
    ours = manual_truth(manual())
    need = {"pages", "page_kinds", "inventory", "steps", "bodies", "final"}
    assert need <= set(real) and need <= set(ours)
    for key in ("page_kinds", "inventory", "steps", "bodies"):
        assert set(real[key][0]) - {"note", "also", "action"} <= set(ours[key][0]), key
    assert set(real["steps"][0]["callouts"][0]) <= set(ours["steps"][0]["callouts"][0])
    assert set(real["steps"][0]["joins"][0]) == set(ours["steps"][0]["joins"][0])
    assert set(real["final"]) == set(ours["final"])


def test_the_cli_draws_the_ikea_layout_and_refuses_what_it_does_not_know(tmp_path: Path) -> None:
    assert tuple(LAYOUTS) == LAYOUT_NAMES
    out = tmp_path / "m"
    result = CliRunner().invoke(app, ["synth", "trestle-stool", "--layout", "ikea", "--out", str(out), "--dpi", "60"])
    assert result.exit_code == 0, result.output
    assert {"manual.pdf", "manual.json", "truth.json", "truth-detections.json", "catalog.yaml",
            "templates/leg.png", "templates/screw.png"} <= {p.relative_to(out).as_posix() for p in out.rglob("*")}
    assert json.loads((out / "manual.json").read_text())["generator"]["layout"] == "ikea"
    for args, fault in ((["--layout", "grid"], "--layout: unknown layout 'grid'"),
                        (["--text-layer"], "--text-layer: only the ikea layout")):
        bad = CliRunner().invoke(app, ["synth", "stool", "--out", str(tmp_path / "x"), *args])
        assert bad.exit_code == 2 and fault in bad.output and not (tmp_path / "x").exists()


@pytest.mark.parametrize(("name", "seed"), [("trestle-stool", 0), ("office-chair", 3), ("bookshelf", 2)])
def test_labels_sit_where_real_manuals_print_them(name: str, seed: int) -> None:
    # A framed callout's article lies inside its frame (never across its outline); an inventory count
    # lies under its own drawing; no article is printed smaller than 1.5 mm (the real ones: 2.0-2.3 mm).
    m = manual(name, seed)
    assert m.record is not None
    for s in m.record.steps:
        for c in s.callouts:
            if c.shape == "box" and c.article_box is not None:
                assert inside(c.article_box, c.box), (s.number, c)
    for it in m.record.inventory:
        assert it.count_box[0] < it.box[2] and it.count_box[2] > it.box[0] - 0.15 * (it.box[2] - it.box[0])
        assert it.count_box[1] >= it.box[3]
    boxes = [c.article_box for s in m.record.steps for c in s.callouts if c.article_box is not None]
    boxes += [it.article_box for it in m.record.inventory]
    assert min(min(b[2] - b[0], b[3] - b[1]) for b in boxes) >= 1.5 * m.dpi / 25.4 - 1
