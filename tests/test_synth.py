"""The synthetic manual generator: product validation, determinism, ground truth, files and the CLI.

Rendering costs seconds, so each product is drawn once per session (at a low resolution where the
test allows) and shared through the cached helpers below.
"""

from __future__ import annotations

import copy
import json
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import atsg
from atsg.cli import app
from atsg.errors import ProductError
from atsg.io.detections import parse_detections
from atsg.synth.manual import SynthManual, synthesize
from atsg.synth.pdf import pdf_bytes
from atsg.synth.product import parse_product
from atsg.synth.scene import play
from atsg.synth.truth import catalog_data, truth_detections, truth_json, truth_manual
from atsg.synth.writer import bundled_products, manual_files, read_product

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "examples" / "office-chair-manual"
PRODUCTS = ("office-chair", "stool", "bookshelf", "trestle-stool", "side-table")
# The chair is drawn at 150 dpi, as it is bundled (seconds, once per session): its tests are slow.
SLOW = pytest.mark.slow
DRAWN = [pytest.param(name, marks=SLOW) if name == "office-chair" else name for name in PRODUCTS]


@cache
def raw(name: str) -> dict[str, Any]:
    data = yaml.safe_load(bundled_products()[name].read_text(encoding="utf-8"))
    assert isinstance(data, dict)
    return data


@cache
def manual(name: str, seed: int = 0, dpi: int = 150) -> SynthManual:
    return synthesize(read_product(name), seed=seed, dpi=dpi)


def units_built(m: SynthManual) -> tuple[tuple[int, str, str, str], ...]:
    g = atsg.build(m.catalog, truth_manual(m))
    assert g.consistent, g.warnings
    return tuple((u.image, u.motion, u.main, u.part) for u in g.units)


# --- the product description --------------------------------------------------------------------


def _edit(path: str, value: Any) -> dict[str, Any]:
    """Return the stool's description with the value at the dotted ``path`` replaced (None deletes it)."""
    data = copy.deepcopy(raw("stool"))
    *head, last = path.split(".")
    node: Any = data
    for key in head:
        node = node[int(key)] if isinstance(node, list) else node[key]
    where: Any = int(last) if isinstance(node, list) else last
    if value is None:
        del node[where]
    else:
        node[where] = value
    return data


@pytest.mark.parametrize(("path", "value", "message"), [
    ("parts.seat.shape.0.kind", "cube", "parts.seat.shape.0.kind: unknown shape kind 'cube'"),
    ("parts.ring.shape.0.radius", None, "parts.ring.shape.0.radius: missing"),
    ("parts.ring.shape.0.radius", "big", "parts.ring.shape.0.radius: Input should be a valid number"),
    ("parts.seat.shape.0.profile.1", [1e300, 0.0], "parts.seat.shape.0.profile.1.0: 1e+300 is out of range"),
    ("steps.1.add.0.explode.2", float("nan"), "steps.1.add.0.explode.2: nan is out of range"),
    ("parts.leg.view", [1e9, 20], "parts.leg.view.0: 1000000000.0 is out of range"),
    ("parts.ring.shape.0.size", 3, "parts.ring.shape.0.size: Extra inputs are not permitted"),
    ("parts.screw.shape.0.head", "star", "parts.screw.shape.0.head: Input should be 'pan'"),
    ("parts.seat.role", "frame", "parts.seat.role: Input should be 'body' or 'fastener'"),
    ("parts.screw.count", 5, "parts.screw.count: 5, but the steps use 4"),
    ("steps.0.main", "table", "steps.0.main: unknown part type 'table'"),
    ("steps.0.main", "screw", "steps.0.main: 'screw' is a fastener; this needs a body part"),
    ("steps.1.add.0.part", None, "steps.1.add.0: Value error, give exactly one of 'part'"),
    ("steps.1.inset", "glide", "steps.1.inset: step 2 shows no 'glide'"),
    ("steps.2.tighten", "screw", None),  # the seat holds screws by then: fine
    ("steps.0.tighten", "screw", "steps.0.tighten: the 'seat' assembly holds no 'screw'"),
    ("steps.1", {"main": "ring", "add": [{"part": "seat"}]}, "a new 'seat' would be read as the live 'seat' assembly"),
    ("steps.3", {"main": "leg"}, "steps: 2 assemblies remain at the end (seat, leg)"),
    ("steps.1.ad", [], "steps.1.ad: Extra inputs are not permitted"),
    ("actions.0", {"main": "seat", "part": "leg"}, "actions.0: a rule has exactly the keys main, part, motion"),
])
def test_a_bad_product_is_one_line_naming_the_key(path: str, value: Any, message: str | None) -> None:
    data = _edit(path, value)
    if message is None:
        play(parse_product(data))
        return
    with pytest.raises(ProductError) as err:
        play(parse_product(data))
    text = str(err.value)
    assert message in text
    assert "\n" not in text


def test_a_main_outranked_by_what_joins_it_is_refused() -> None:
    data = _edit("parts.ring.rank", 9)
    with pytest.raises(ProductError, match=r"steps\.1: 'ring' outranks the step's main 'seat'"):
        play(parse_product(data))


def test_a_pair_without_an_action_rule_is_refused() -> None:
    data = copy.deepcopy(raw("stool"))
    data["actions"] = [a for a in data["actions"] if a["part"] != "glide"]
    with pytest.raises(ProductError, match=r"steps\.2: no action rule joins 'glide' onto 'seat'"):
        play(parse_product(data))


def test_a_bad_product_file_is_named_and_the_cli_writes_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_edit("parts.ring.shape.0.radius", None)), encoding="utf-8")
    with pytest.raises(ProductError, match=r"bad\.yaml: parts\.ring\.shape\.0\.radius: missing"):
        read_product(bad)
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["synth", str(bad), "--out", str(out)])
    assert (result.exit_code, result.stdout, result.stderr) == (
        2, "", f"atsg: error: {bad}: parts.ring.shape.0.radius: missing\n")
    assert not out.exists()


# --- the drawn manual and its truth -------------------------------------------------------------


@SLOW  # three manuals drawn
def test_the_same_seed_draws_the_same_manual_and_another_seed_does_not() -> None:
    a, b = manual("stool", 3, 80), synthesize(read_product("stool"), seed=3, dpi=80)
    assert all(np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(a.pages, b.pages, strict=True))
    assert truth_json(a) == truth_json(b)
    assert manual_files(a)["manual.pdf"] == manual_files(b)["manual.pdf"]
    c = manual("stool", 4, 80)
    assert any(not np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(a.pages, c.pages, strict=True))


@pytest.mark.parametrize("name", DRAWN)
def test_truth_boxes_lie_inside_their_images_and_regions_on_their_pages(name: str) -> None:
    m = manual(name, 0, 100 if name != "office-chair" else 150)
    truth = truth_json(m)
    assert truth["schema"] == "atsg-truth/1" and truth["dpi"] == m.dpi
    for im in truth["images"]:
        page = m.pages[im["page"] - 1]
        x1, y1, x2, y2 = im["region"]
        assert 0 <= x1 < x2 <= page.width and 0 <= y1 < y2 <= page.height
        for o in im["objects"]:
            bx1, by1, bx2, by2 = o["box"]
            assert 0 <= bx1 <= bx2 <= x2 - x1 and 0 <= by1 <= by2 <= y2 - y1, (im["image"], o)
        if im["kind"] == "step":
            assert any(o["visible"] for o in im["objects"])


@pytest.mark.parametrize("name", DRAWN)
def test_truth_detections_build_the_true_units(name: str) -> None:
    m = manual(name, 0, 100 if name != "office-chair" else 150)
    assert units_built(m) == m.units
    again = parse_detections(truth_detections(m), m.catalog)
    assert again == truth_manual(m)


def test_a_repeated_step_is_played_as_the_method_reads_its_mark() -> None:
    pl = play(read_product("trestle-stool"))
    assert [sc.repeat for sc in pl.steps] == [2, 2, 1, 2, 1]
    # (a) a side frame built twice; (b) a brace on each; (c) glides on one side, then the other.
    assert [u[2] for u in pl.steps[0].units] == ["leg", "leg", "screw", "screw"] * 2
    assert [u[2] for u in pl.steps[1].units] == ["brace", "dowel", "dowel"] * 2
    assert [u[2] for u in pl.steps[3].units] == ["glide"] * 4
    assert {p.name: p.count for p in pl.catalog.parts} == {
        "seat": 1, "rail": 2, "leg": 4, "brace": 2, "screw": 4, "dowel": 4, "bolt": 4, "glide": 4}
    # Drawn once: the step shows one copy's new parts.
    assert sum(1 for s in pl.steps[0].shown if s.type == "leg") == 2


def test_a_repeated_step_that_joins_an_assembly_is_refused() -> None:
    data = copy.deepcopy(raw("trestle-stool"))
    data["steps"][2]["repeat"] = 2
    with pytest.raises(ProductError, match=r"steps\.2\.repeat: a repeated step joins new parts only"):
        play(parse_product(data))


@SLOW
def test_the_office_chair_is_the_papers_manual() -> None:
    m = manual("office-chair")
    kinds = [im.kind for im in m.images]
    assert kinds == ["parts"] + ["step"] * 6
    assert len(m.pages) == 4  # the parts list, then two steps a page
    per_step = [[(u[1], u[3]) for u in m.units if u[0] == i] for i in range(1, 7)]
    assert per_step == [
        [("place", "seat_plate")] + [("screw", "screw")] * 4,
        [("place", "back_rest")] + [("screw", "screw")] * 4,
        [],
        [("insert", "caster")] * 5,
        [("insert", "cylinder")],
        [("insert", "seat")],
    ]
    steps = [im for im in m.images if im.kind == "step"]
    # The paper's false detections come from the insets of steps 2 and 5; a caster hides in step 4.
    assert [o.label for o in steps[1].objects if o.inset] == ["screw"]
    assert [o.label for o in steps[4].objects if o.inset] == ["cylinder"]
    assert sum(1 for o in steps[3].objects if o.label == "caster" and o.visible) == 4
    # Inserted screws show only their heads: never something to detect.
    assert not any(o.visible for s in steps for o in s.objects if o.label == "screw" and o.mounted)


# --- files and the command line -----------------------------------------------------------------


def test_the_pdf_has_one_page_per_image() -> None:
    m = manual("bookshelf", 0, 100)
    data = pdf_bytes(m.pages, m.dpi)
    assert data.startswith(b"%PDF-1.4") and data.rstrip().endswith(b"%%EOF")
    pdfium = pytest.importorskip("pypdfium2")
    doc = pdfium.PdfDocument(data)
    assert len(doc) == len(m.pages) == 3
    w, h = doc[0].get_size()
    assert (round(w * m.dpi / 72), round(h * m.dpi / 72)) == m.pages[0].size


def test_the_cli_writes_a_manual_that_atsg_build_reads(tmp_path: Path) -> None:
    out = tmp_path / "stool"
    result = CliRunner().invoke(app, ["synth", "stool", "--out", str(out), "--dpi", "80", "--seed", "1"])
    assert (result.exit_code, result.stderr) == (0, ""), result.output
    assert result.stdout == f"stool: 3 pages, 4 steps, 13 units; wrote 32 files to {out}\n"
    names = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert len(names) == 33  # the 32 files it names and the .atsg marker of a folder atsg wrote
    assert {"manual.pdf", "catalog.yaml", "truth.json", "truth-detections.json", "pages/page-001.png",
            "pages/page-003.png", "templates/leg.png", "templates/screw.png"} <= names
    catalog = atsg.load_catalog(out / "catalog.yaml")
    for p in catalog.parts:
        assert p.templates == (f"templates/{p.name}.png",)
        assert (out / p.templates[0]).stat().st_size > 0
    built = tmp_path / "built"
    result = CliRunner().invoke(app, ["build", "--catalog", str(out / "catalog.yaml"), "--detections",
                                      str(out / "truth-detections.json"), "--out", str(built), "--no-render"])
    assert result.exit_code == 0, result.output
    graph = json.loads((built / "atsg.json").read_text())
    units = [[u["image"], u["motion"], u["main"], u["part"]] for u in graph["units"]]
    assert units == json.loads((out / "truth.json").read_text())["units"]


def _strip_boxes(truth: dict[str, Any]) -> tuple[Any, list[list[float]]]:
    boxes = [o.pop("box") for im in truth["images"] for o in im["objects"]]
    regions = [im.pop("region") for im in truth["images"]]
    return truth, boxes + regions


@SLOW
def test_the_bundled_office_chair_manual_is_what_the_generator_draws() -> None:
    m = manual("office-chair")
    # Boxes may move by a pixel where another machine rounds a float differently; the rest is exact.
    stored, stored_boxes = _strip_boxes(json.loads((BUNDLED / "truth.json").read_text()))
    drawn, drawn_boxes = _strip_boxes(json.loads(json.dumps(truth_json(m))))
    assert stored == drawn
    assert np.allclose(np.asarray(stored_boxes), np.asarray(drawn_boxes), atol=2.0)
    det = json.loads((BUNDLED / "truth-detections.json").read_text())
    assert [[d["label"] for d in im["detections"]] for im in det["images"]] == \
        [[d.label for d in im.detections] for im in truth_manual(m).images]
    names = {k: f"templates/{k}.png" for k in m.templates}
    assert yaml.safe_load((BUNDLED / "catalog.yaml").read_text()) == catalog_data(m, names)
    assert len(list((BUNDLED / "pages").glob("page-*.png"))) == len(m.pages)
