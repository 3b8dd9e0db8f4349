"""``run_manual`` (and ``atsg run`` on it) writes each stage as it completes: a stage that cannot run stops the
run with its one line and exit code, and the stages before it keep their files; what the cell lacks for
the catalog is refused before anything is detected; the bundled cells plan every generated product."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from atsg.catalog import parse_catalog
from atsg.cli import app
from atsg.errors import InputError
from atsg.io import run_folder as rf
from atsg.io.guard import MARKER
from atsg.method import build
from atsg.model import ImageKind
from atsg.pipeline import RunOptions, run_manual
from atsg.plan import problem, schedule
from atsg.plan.bundled import BUNDLED_CELLS
from atsg.plan.cell import read_cell
from atsg.plan.needs import lacks
from tests.corpus import EXAMPLES

MANUAL = EXAMPLES / "office-chair-manual"
LABELS = MANUAL / "truth-detections.json"
runner = CliRunner()
DETECTED = ["detections.json", "images.json", "images/", "overlays/"]
# The truth's images are named image-1, ...; the PDF's page-002-1, ...: the labels detector says so.
MATCHED = (f"warning: {LABELS}: no label names an image of this manual; matched its 7 label images to the "
           "instruction images in order\n")


def labels_options(**more: object) -> RunOptions:
    return RunOptions(detector="labels", labels=LABELS, render=False, **more)  # type: ignore[arg-type]


def catalog_without(tmp_path: Path, main: str, part: str) -> Path:
    """Return a copy of the bundled chair's catalog with no rule joining ``part`` onto ``main``."""
    data = yaml.safe_load((MANUAL / "catalog.yaml").read_text())
    data["actions"] = [a for a in data["actions"] if (a["main"], a["part"]) != (main, part)]
    (tmp_path / "templates").symlink_to(MANUAL / "templates")
    path = tmp_path / "catalog.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def cli(out: Path, catalog: Path, *more: str) -> tuple[int, str, str]:
    result = runner.invoke(app, ["run", str(MANUAL / "manual.pdf"), "--catalog", str(catalog), "--out", str(out),
                                 "--detector", "labels", "--labels", str(LABELS), "--no-render", *more])
    return result.exit_code, result.stdout, result.stderr


def test_run_manual_writes_every_stage_and_says_so_in_run_json(tmp_path: Path) -> None:
    out = tmp_path / "o"
    result = run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", out, labels_options())
    assert result.graph.consistent and result.plan is not None and result.report is None
    assert [(s.stage, s.files) for s in result.stages] == [
        ("detect", (*DETECTED, "decode.json")),
        ("build", ("overlays/", "atsg.json", "report.md")),
        ("plan", ("plan.json", "gantt.png", "domain.pddl", "problem.pddl", "plan.pddl", "plan.bt.xml", "plan.csv"))]
    record = rf.read_run_record(out)
    assert record.stages == result.stages and record.stopped is None
    assert dict(record.options)["detector"] == "labels" and dict(record.options)["labels"] == str(LABELS)
    assert (len(result.manual.images), result.parts_lists, result.detections) == (7, 1, 41)
    assert dict(record.decoding) == {"candidates": 34, "taken": 34, "refused": 0, "taken_below_threshold": 0,
                                     "greedy_images": 0, "repairs": 0, "reverted": ""}


def test_no_decode_takes_what_the_detector_kept_and_says_nothing_of_decoding(tmp_path: Path) -> None:
    result = run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", tmp_path / "o",
                        labels_options(decode=False, cell=None))
    assert result.decoded is None and not (tmp_path / "o/decode.json").exists()
    assert rf.read_run_record(tmp_path / "o").decoding == ()


def test_a_join_with_no_rule_stops_the_run_and_keeps_the_detections(tmp_path: Path) -> None:
    out = tmp_path / "o"
    catalog = catalog_without(tmp_path, "base", "seat")
    code, stdout, stderr = cli(out, catalog, "--no-decode")  # decoding would refuse the seat (exit 1)
    assert code == 2
    assert stdout == f"kept detections.json, images.json, images/, overlays/ in {out}\n"
    assert stderr == MATCHED + (f"atsg: error: {catalog}: no action rule joins 'seat' onto 'base'; add one "
                                "under 'actions' (main: base, part: seat, or a '*' rule)\n")
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "detections.json", "images", "images.json", "overlays",
                                                     "run.json"]
    record = rf.read_run_record(out)
    assert [s.stage for s in record.stages] == ["detect"] and record.stopped == "build"
    assert record.reason is not None and "no action rule joins 'seat' onto 'base'" in record.reason
    assert len(list((out / "overlays").iterdir())) == len(rf.read_images(out).images) == 7
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging folder left behind


def test_a_unit_the_cell_cannot_do_stops_the_plan_and_keeps_the_atsg(tmp_path: Path) -> None:
    # Every tool and motion is there, but with holding: arm the wrench's screws need a second arm holding
    # the seat with a gripper, and only the left arm carries both: the plan stage cannot run.
    cell = yaml.safe_load((Path(__file__).parents[1] / "cells/dual-arm.yaml").read_text())
    cell["holding"] = "arm"
    cell["arms"] = [{"name": "left", "tools": ["gripper", "wrench"]}, {"name": "right", "tools": ["hammer"]}]
    (tmp_path / "cell.yaml").write_text(yaml.safe_dump(cell))
    out = tmp_path / "o"
    code, stdout, stderr = cli(out, MANUAL / "catalog.yaml", "--cell", str(tmp_path / "cell.yaml"))
    assert code == 2
    assert stdout == (f"kept detections.json, images.json, images/, overlays/, decode.json, atsg.json, report.md "
                      f"in {out}\n")
    assert stderr == MATCHED + (f"atsg: error: {tmp_path / 'cell.yaml'}: unit u1 needs two arms, one with "
                                "'gripper' and one with 'gripper' to hold the seat; cell 'dual-arm' has only 'left'\n")
    assert (out / "atsg.json").is_file() and not (out / "plan.json").exists()
    record = rf.read_run_record(out)
    assert [s.stage for s in record.stages] == ["detect", "build"] and record.stopped == "plan"


def test_what_the_cell_lacks_is_refused_before_anything_is_detected(tmp_path: Path) -> None:
    cell = yaml.safe_load((Path(__file__).parents[1] / "cells/dual-arm.yaml").read_text())
    del cell["motions"]["insert"]
    cell["arms"] = [{"name": a["name"], "tools": [t for t in a["tools"] if t != "wrench"]} for a in cell["arms"]]
    (tmp_path / "cell.yaml").write_text(yaml.safe_dump(cell))
    out = tmp_path / "o"
    code, stdout, stderr = cli(out, MANUAL / "catalog.yaml", "--cell", str(tmp_path / "cell.yaml"))
    assert (code, stdout) == (2, "")
    assert stderr == (f"atsg: error: {tmp_path / 'cell.yaml'}: cell 'dual-arm' lacks motion 'insert' (action "
                      f"base/caster); tool 'wrench' (hand of screw), which {MANUAL / 'catalog.yaml'} needs to plan "
                      "(add them to the cell, or run with no plan: --cell none)\n")
    assert not out.exists()


def test_unknown_choices_are_refused_before_any_work(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="unknown detector 'yolo'; choose from template, onnx, labels"):
        run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", tmp_path / "o", RunOptions(detector="yolo"))
    with pytest.raises(InputError, match="unknown scheduler 'fast'; choose from sequential, list, cpsat"):
        run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", tmp_path / "o", RunOptions(scheduler="fast"))
    assert not (tmp_path / "o").exists()


def test_lacks_names_each_missing_motion_and_tool_once() -> None:
    catalog = parse_catalog({"product": "p", "parts": {
        "a": {"role": "body", "rank": 2, "count": 1, "hand": "gripper"},
        "b": {"role": "body", "rank": 1, "count": 2, "hand": "suction"},
        "c": {"role": "fastener", "rank": 1, "count": 2, "hand": "suction"}},
        "actions": [{"main": "a", "part": "b", "motion": "glue"}, {"main": "*", "part": "c", "motion": "glue"},
                    {"main": "*", "part": "*", "motion": "place"}]})
    cell, _ = read_cell("single-arm")
    assert lacks(catalog, cell) == ("motion 'glue' (action a/b)", "tool 'suction' (hand of b, c)")
    assert lacks(parse_catalog(yaml.safe_load((MANUAL / "catalog.yaml").read_text())), cell) == ()


@pytest.mark.slow
@pytest.mark.parametrize("cell_name", BUNDLED_CELLS)
def test_the_bundled_cells_plan_every_generated_product(cell_name: str) -> None:
    from atsg.synth.manual import synthesize
    from atsg.synth.truth import truth_manual
    from atsg.synth.writer import bundled_products, read_product

    cell, _ = read_cell(cell_name)
    products = bundled_products()
    assert {"office-chair", "stool", "bookshelf"} <= set(products)
    for name, path in products.items():
        m = synthesize(read_product(path), seed=0, dpi=50)
        assert lacks(m.catalog, cell) == (), name
        graph = build(m.catalog, truth_manual(m))
        plan = schedule(problem(graph, cell), "list")
        assert sum(len(lane.primitives) for lane in plan.lanes) >= 4 * len(graph.units), name


def test_the_cells_folder_shows_the_bundled_cells_themselves() -> None:
    """``cells/`` beside the README holds links to the cells the package ships, not copies to keep equal."""
    root = Path(__file__).parents[1]
    for name in BUNDLED_CELLS:
        shown = root / "cells" / f"{name}.yaml"
        assert shown.is_symlink() and shown.resolve() == (root / "src/atsg/plan/cells" / f"{name}.yaml").resolve()
    assert BUNDLED_CELLS == ("dual-arm", "single-arm")


def test_a_cell_that_is_neither_a_file_nor_bundled_is_one_line() -> None:
    with pytest.raises(InputError, match="no such file"):
        read_cell("triple-arm")


def test_run_json_is_valid_json_with_its_schema(tmp_path: Path) -> None:
    run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", tmp_path / "o", labels_options(cell=None))
    data = json.loads((tmp_path / "o/run.json").read_text())
    assert data["schema"] == "atsg-run/1" and [s["stage"] for s in data["stages"]] == ["detect", "build"]


def test_a_library_caller_may_run_a_manual_twice_into_the_same_folder(tmp_path: Path) -> None:
    # The first run's own files (its images, read back for the report) are not inputs of the second.
    drawn = RunOptions(detector="labels", labels=LABELS, render=True)
    first = run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", tmp_path / "o", drawn)
    again = run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", tmp_path / "o", drawn)
    assert again.graph == first.graph and [s.stage for s in again.stages] == ["detect", "build", "plan"]


def test_the_overlays_show_the_atsgs_corrections_as_a_single_pass_would(tmp_path: Path) -> None:
    from atsg.ingest import instruction_images
    from atsg.pipeline.write import png
    from atsg.render.overlay import marks_for, overlay

    out = tmp_path / "o"
    result = run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", out, labels_options(cell=None))
    pages = {im.name: im for im in instruction_images(MANUAL / "manual.pdf")}
    corrected = 0
    step = 0
    for im in result.manual.images:
        page = pages.get(im.name) or next(p for p in pages.values() if p.page == 1)  # the joined parts list
        if im.kind is ImageKind.PARTS:
            continue
        step += 1
        marks, lines = marks_for(result.graph, step, im.detections)
        expected = overlay(page.pixels, im.detections, marks, lines)
        assert (out / rf.overlay_file(im.name)).read_bytes() == expected, im.name
        assert (out / rf.image_file(im.name)).read_bytes() == png(page.pixels)
        corrected += bool(lines) or any(m.note for m in marks)
    assert corrected >= 1  # the chair's truth needs a regrouping: at least one overlay was redrawn


def test_each_stage_and_its_run_json_appear_in_one_swap(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from atsg.io import files

    swaps: list[list[str]] = []
    real = files._exchange

    def watched(stage: Path, target: Path) -> bool:
        swaps.append(sorted(p.name for p in stage.iterdir()))
        return real(stage, target)

    monkeypatch.setattr(files, "_exchange", watched)
    run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", tmp_path / "o", labels_options(cell=None))
    # The detection stage makes the folder (one rename); the ATSG stage swaps in the whole folder once.
    assert swaps == [[MARKER, "atsg.json", "decode.json", "detections.json", "images", "images.json", "overlays",
                      "report.md", "run.json"]]


def _long_chair(tmp_path: Path, pages: int) -> tuple[Path, Path]:
    """Return the bundled chair's manual with its step pages repeated until it has ``pages`` pages, and
    its true detections named after the first pages' images (the repeats get none)."""
    import pypdfium2 as pdfium

    src = pdfium.PdfDocument(str(MANUAL / "manual.pdf"))
    doc = pdfium.PdfDocument.new()
    doc.import_pages(src)
    while len(doc) < pages:
        doc.import_pages(src, [1 + (len(doc) - 1) % 3])
    pdf = tmp_path / f"long-{pages}.pdf"
    doc.save(str(pdf))
    truth = json.loads(LABELS.read_text())
    names = ["page-001", *(f"page-00{p}-{k}" for p in (2, 3, 4) for k in (1, 2))]
    for im, name in zip(truth["images"], names, strict=True):
        im["image"] = name
    labels = tmp_path / "labels.json"
    labels.write_text(json.dumps(truth))
    return pdf, labels


@pytest.mark.slow
def test_a_long_manual_runs_in_bounded_memory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # Every instruction image is held from the cut to the writing of its files: compressed, 48 more pages
    # add far less than their 96 images' pixels (at 100 dpi) to the child's own peak (VmHWM): 5 MB where
    # holding them as pixels added 72.
    from . import hostile
    from .hostile import atsg

    monkeypatch.setattr(hostile, "TIMEOUT_S", 600.0)
    peaks = {}
    for n in (16, 64):
        pdf, labels = _long_chair(tmp_path, n)
        out = tmp_path / f"out-{n}"
        r = atsg("run", pdf, "--catalog", MANUAL / "catalog.yaml", "--detector", "labels", "--labels", labels,
                 "--out", out, "--dpi", "100", "--cell", "none", "--no-render", "--no-decode", preexec=None)
        assert r.code in (0, 1), r.err
        assert len(list((out / "images").iterdir())) == 1 + 2 * (n - 1)
        peaks[n] = r.max_rss_kb
    raw = 48 * 827 * 1169 * 3 / 1024  # kB of the 48 pages' pixels, cut into 96 step images
    assert peaks[64] - peaks[16] < 0.15 * raw, peaks
