"""Hostile and huge inputs through the real CLI, each in a child process under a memory limit and a
timeout (tests/hostile.py): every case is refused with one line and exit code 2, or works where the
input is odd but not bad, and nothing is written outside ``--out``.

The table covers each kind of fault once per reader or writer: names that would be paths, inputs
that lie outside their folder or are not regular files, outputs that would replace inputs or a
stranger's folder, sizes past :mod:`atsg.limits`, numbers that are not numbers, and files that are
not what they claim. The slow cases (a run per name, large files) are marked ``slow``.
"""

from __future__ import annotations

import json
import os
import resource
import signal
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from atsg import limits
from atsg.io.guard import MARKER
from tests.corpus import CORPUS
from tests.hostile import Result, atsg, mini_run, refused, run_args, snapshot, tiny_pdf, write_yaml

CHAIR = CORPUS["office-chair"]
HOSTILE_NAMES = ["../../escaped", "/tmp/atsg-absolute", "a\x00b", "x" * 300, "CON", "nul.txt", ".", "..",
                 "<!--<script>", "a\\b", "\u00e9t\u00e9 1", "trailing. "]

Case = Callable[[Path], tuple[list[Any], tuple[str, ...] | None]]  # -> (args, words of the refusal | None: works)
CASES: dict[str, Case] = {}


def case(fn: Case) -> Case:
    CASES[fn.__name__] = fn
    return fn


def _build(cat: Path, det: Path, out: Path) -> list[Any]:
    return ["build", "--catalog", cat, "--detections", det, "--out", out, "--no-render"]


def _ran(w: Path) -> dict[str, Path]:
    """Write the tiny manual into ``w/m`` and run it into ``w/run``; return its paths."""
    p = mini_run(w / "m")
    r = atsg(*run_args(p, w / "run"))
    assert r.code == 0, r.err
    return p


def _chair_run(w: Path) -> Path:
    """Build the chair into ``w/run``, in this process's own CLI child; return the folder."""
    r = atsg(*_build(CHAIR.catalog, CHAIR.detections, w / "run"))
    assert r.code == 0, r.err
    return w / "run"


# --- inputs that are not regular files, or too large -------------------------------------------------

@case
def catalog_is_dev_zero(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    return _build(Path("/dev/zero"), CHAIR.detections, w / "out"), ("/dev/zero", "not a regular file")


@case
def catalog_is_a_fifo(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    os.mkfifo(w / "catalog.yaml")  # opening it for reading would block forever
    return _build(w / "catalog.yaml", CHAIR.detections, w / "out"), ("catalog.yaml", "not a regular file")


@case
def template_is_a_fifo(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    p = mini_run(w / "m")
    cat = yaml.safe_load(p["catalog"].read_text())
    cat["parts"]["lid"]["templates"] = ["lid.png"]
    write_yaml(p["catalog"], cat)
    os.mkfifo(w / "m" / "lid.png")
    return ["run", p["manifest"], "--catalog", p["catalog"], "--cell", "none", "--out", w / "out"], \
        ("lid.png", "not a regular file")


@case
def catalog_over_the_size_limit(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    big = w / "catalog.yaml"
    with big.open("wb") as f:
        f.truncate(limits.TEXT_BYTES + 1)  # sparse: nothing is really written
    return _build(big, CHAIR.detections, w / "out"), ("catalog.yaml", "limit")


@case
def count_of_a_billion(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    cat = yaml.safe_load(CHAIR.catalog.read_text())
    cat["parts"]["screw"]["count"] = 1_000_000_000
    return _build(write_yaml(w / "catalog.yaml", cat), CHAIR.detections, w / "out"), ("count", "limit")


@case
def detections_past_the_limit(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    det = w / "detections.json"
    det.write_text(json.dumps({"images": [{"detections": ["seat"] * (limits.DETECTIONS_PER_IMAGE + 1)}]}))
    return _build(CHAIR.catalog, det, w / "out"), ("detections.json", "limit")


@case
def huge_pdf_page(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "manual.pdf").write_bytes(tiny_pdf(14400, 14400))  # 200 x 200 inches: 553 bytes of PDF
    p = mini_run(w / "m")
    p["manifest"] = w / "manual.pdf"
    return run_args(p, w / "out"), ("manual.pdf", "limit")


@case
def manifest_dpi_past_the_limit(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "m").mkdir()
    (w / "m" / "manual.pdf").write_bytes(tiny_pdf(595, 842))
    p = mini_run(w / "m")
    write_yaml(p["manifest"], {"source": "manual.pdf", "dpi": 1200, "pages": [{"page": 1}]})
    return run_args(p, w / "out"), ("manifest.yaml", "dpi")


@case
def decompression_bomb_png(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    from PIL import Image

    p = mini_run(w / "m")
    Image.new("1", (20000, 20000), 1).save(w / "m" / "page.png")  # 20000 x 20000 pixels in some 50 kB
    return run_args(p, w / "out"), ("page.png", "limit")


@case
def synth_ring_of_two_million(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    from atsg.synth.writer import bundled_products

    prod = yaml.safe_load(bundled_products()["stool"].read_text())
    for step in prod["steps"]:
        for item in step.get("add", []):
            if "ring" in item:
                item["ring"]["n"] = 2_000_000
    return ["synth", write_yaml(w / "p.yaml", prod), "--out", w / "out", "--dpi", "50"], ("p.yaml", "limit")


# --- structure and numbers ----------------------------------------------------------------------------

@case
def yaml_nested_1000_deep(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "catalog.yaml").write_text("product: " + "[" * 1000 + "]" * 1000 + "\n")
    return _build(w / "catalog.yaml", CHAIR.detections, w / "out"), ("catalog.yaml", "nested")


@case
def json_nested_1100_deep(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "d.json").write_text('{"images": ' + "[" * 1100 + "]" * 1100 + "}")
    return _build(CHAIR.catalog, w / "d.json", w / "out"), ("d.json", "nested")


@case
def json_nested_1000_deep(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "d.json").write_text('{"images": ' + "[" * 1000 + "]" * 1000 + "}")
    return _build(CHAIR.catalog, w / "d.json", w / "out"), ("d.json",)


@case
def duplicate_yaml_key(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    text = CHAIR.catalog.read_text() + "product: another\n"
    (w / "catalog.yaml").write_text(text)
    return _build(w / "catalog.yaml", CHAIR.detections, w / "out"), ("catalog.yaml", "'product'", "twice")


@case
def box_of_400_digits(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "d.json").write_text('{"images": [{"detections": [{"label": "seat", "box": [0, 0, 1%s, 5]}]}]}' % ("0" * 400))
    return _build(CHAIR.catalog, w / "d.json", w / "out"), ("d.json", "digits", "limit")


@case
def nan_box(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "d.json").write_text('{"images": [{"detections": [{"label": "seat", "box": [0, 0, NaN, 5]}]}]}')
    return _build(CHAIR.catalog, w / "d.json", w / "out"), ("d.json", "NaN")


@case
def box_of_1e300(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "d.json").write_text('{"images": [{"detections": [{"label": "seat", "box": [0, 0, 1e300, 5]}]}]}')
    return _build(CHAIR.catalog, w / "d.json", w / "out"), ("d.json", "box")


def _cell(w: Path, duration: str) -> Path:
    from atsg.plan import cell as cell_module

    text = (Path(cell_module.__file__).parent / "cells" / "dual-arm.yaml").read_text()
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("tool_change:"))
    lines[i] = f"tool_change: {duration}"
    (w / "cell.yaml").write_text("\n".join(lines) + "\n")
    return w / "cell.yaml"


@case
def cell_duration_inf(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    return ["plan", _chair_run(w) / "atsg.json", "--cell", _cell(w, ".inf"), "--out", w / "out"], ("cell.yaml", "inf")


@case
def cell_duration_1e300(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    return ["plan", _chair_run(w) / "atsg.json", "--cell", _cell(w, "1.0e+300"), "--out", w / "out"], ("cell.yaml",)


@case
def cell_duration_1e10(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    return ["plan", _chair_run(w) / "atsg.json", "--cell", _cell(w, "1.0e+10"), "--out", w / "out"], \
        ("cell.yaml", "tool_change")


def _plan_with(w: Path, edit: Callable[[str], str]) -> Path:
    run = _chair_run(w)
    r = atsg("plan", run / "atsg.json", "--out", run, "--scheduler", "list")
    assert r.code == 0, r.err
    plan = run / "plan.json"
    plan.write_text(edit(plan.read_text()))
    return run


@case
def plan_json_infinity_validate(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    run = _plan_with(w, lambda t: t.replace('"makespan": ', '"makespan": Infinity, "x": ', 1))
    return ["plan", run / "atsg.json", "--validate", run / "plan.json"], ("plan.json", "Infinity")


@case
def plan_json_infinity_report(w: Path) -> tuple[list[Any], None]:
    run = _plan_with(w, lambda t: t.replace('"makespan": ', '"makespan": Infinity, "x": ', 1))
    return ["report", run], None  # the report says the plan is unusable, and is written


def _edited_graph(w: Path, edit: Callable[[dict[str, Any]], None]) -> Path:
    run = _chair_run(w)
    data = json.loads((run / "atsg.json").read_text())
    edit(data)
    (run / "atsg.json").write_text(json.dumps(data))
    return run / "atsg.json"


@case
def plan_of_no_units(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    def empty(d: dict[str, Any]) -> None:
        d.update(units=[], nodes=[], edges=[], instances=[], corrections=[])
    return ["plan", _edited_graph(w, empty), "--out", w / "out"], ("atsg.json", "no units")


@case
def unit_naming_a_type_it_has_not(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    def ghost(d: dict[str, Any]) -> None:
        d["units"][0]["part"] = "ghost"
    return ["plan", _edited_graph(w, ghost), "--out", w / "out"], ("atsg.json", "ghost")


@case
def eval_against_another_products_truth(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    _ran(w)
    truth = json.loads((CORPUS["office-chair-synth"].catalog.parent / "truth.json").read_text())
    (w / "truth.json").write_text(json.dumps(truth))
    return ["eval", w / "run", "--truth", w / "truth.json"], ("truth.json", "office-chair")


# --- inputs outside their folder ----------------------------------------------------------------------

def _template_at(w: Path, where: str | Path) -> tuple[list[Any], tuple[str, ...]]:
    p = mini_run(w / "m")
    cat = yaml.safe_load(p["catalog"].read_text())
    cat["parts"]["lid"]["templates"] = [str(where)]
    write_yaml(p["catalog"], cat)
    return ["run", p["manifest"], "--catalog", p["catalog"], "--cell", "none", "--out", w / "out"], ("outside",)


@case
def template_absolute(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    mini_run(w / "secret")
    return _template_at(w, w / "secret" / "page.png")


@case
def template_dotdot(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    mini_run(w / "secret")
    return _template_at(w, "../secret/page.png")


@case
def template_symlink_out(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    mini_run(w / "secret")
    args, words = _template_at(w, "lid.png")
    (w / "m" / "lid.png").symlink_to(w / "secret" / "page.png")
    return args, words


@case
def manifest_page_outside(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    mini_run(w / "secret")
    p = mini_run(w / "m")
    write_yaml(p["manifest"], {"pages": [{"file": "../secret/page.png"}]})
    return run_args(p, w / "out"), ("outside",)


@case
def manifest_source_absolute(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "manual.pdf").write_bytes(tiny_pdf(595, 842))
    p = mini_run(w / "m")
    write_yaml(p["manifest"], {"source": str(w / "manual.pdf"), "pages": [{"page": 1}]})
    return run_args(p, w / "out"), ("outside",)


@case
def report_image_symlink_out(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    _ran(w)
    image = next((w / "run" / "images").iterdir())
    image.unlink()
    image.symlink_to(w / "m" / "page.png")
    return ["report", w / "run"], ("outside",)


# --- outputs ------------------------------------------------------------------------------------------

@case
def out_is_a_file(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "out").write_text("mine")
    return _build(CHAIR.catalog, CHAIR.detections, w / "out"), ("out", "is a file")


@case
def out_under_a_file(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "file").write_text("mine")
    return _build(CHAIR.catalog, CHAIR.detections, w / "file" / "out"), ("file",)


@case
def out_under_dev_null(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    return _build(CHAIR.catalog, CHAIR.detections, Path("/dev/null/x")), ("/dev/null",)


@case
def out_dangling_symlink(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "out").symlink_to(w / "nowhere")
    return _build(CHAIR.catalog, CHAIR.detections, w / "out"), ("out", "symbolic link")


@case
def out_is_a_strangers_folder(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    (w / "out").mkdir()
    (w / "out" / "thesis.tex").write_text("years of work")
    return _build(CHAIR.catalog, CHAIR.detections, w / "out"), ("out", MARKER)


@case
def out_is_the_folder_of_the_inputs(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    p = mini_run(w / "m")
    return run_args(p, w / "m"), ("m",)


@case
def run_images_into_their_own_folder(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    p = _ran(w)
    # the run's own images as the manual, written into the same run folder: they would be replaced
    labels = w / "run" / "detections.json"
    return ["run", w / "run" / "images", "--catalog", p["catalog"], "--detector", "labels", "--labels", labels,
            "--cell", "none", "--out", w / "run"], ("replace",)


@case
def eval_json_is_a_folder(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    _ran(w)
    (w / "keep").mkdir()
    (w / "keep" / "data.txt").write_text("mine")
    truth = {"schema": "atsg-truth/1", "images": [], "units": []}
    (w / "truth.json").write_text(json.dumps(truth))
    return ["eval", w / "run", "--truth", w / "truth.json", "--json", w / "keep"], ("keep", "folder")


@case
def eval_json_is_the_truth(w: Path) -> tuple[list[Any], tuple[str, ...]]:
    _ran(w)
    truth = {"schema": "atsg-truth/1", "images": [], "units": []}
    (w / "truth.json").write_text(json.dumps(truth))
    return ["eval", w / "run", "--truth", w / "truth.json", "--json", w / "truth.json"], ("truth.json", "input")


def _no_big_files() -> None:  # in the child: a file may not grow past 4 kB, as on a full disk
    resource.setrlimit(resource.RLIMIT_AS, (1536 * 2**20, 1536 * 2**20))
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write fails (EFBIG) instead of killing the process


# --- the table ----------------------------------------------------------------------------------------

SLOW = {"eval_against_another_products_truth", "plan_json_infinity_validate", "plan_json_infinity_report",
        "cell_duration_inf", "cell_duration_1e300", "cell_duration_1e10", "plan_of_no_units",
        "unit_naming_a_type_it_has_not", "run_images_into_their_own_folder", "eval_json_is_a_folder",
        "eval_json_is_the_truth", "report_image_symlink_out", "synth_ring_of_two_million"}


def _check(w: Path, out_names: tuple[str, ...], r: Result, words: tuple[str, ...] | None, before: set[str]) -> None:
    if words is None:
        assert r.code == 0, r.err
    else:
        assert refused(r, *words), (r.code, r.lines)
    assert "Traceback" not in r.err
    # the largest resident size of any child so far (kB on Linux): every case stays under 1 GB
    assert r.max_rss_kb < 2**20, "the child used over 1 GB"
    new = {p for p in snapshot(w) - before if p.split(os.sep)[0] not in out_names}
    assert not new, f"written outside --out: {sorted(new)[:5]}"


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in CASES])
def test_hostile_case(name: str, tmp_path: Path) -> None:
    w = tmp_path / "w"
    w.mkdir()
    args, words = CASES[name](w)
    before = snapshot(w)
    r = atsg(*args)
    _check(w, ("out", "run"), r, words, before)


@pytest.mark.slow
@pytest.mark.parametrize("name", HOSTILE_NAMES)
def test_region_names_stay_inside_out(name: str, tmp_path: Path) -> None:
    w = tmp_path / "w"
    p = mini_run(w / "m", name=name)
    before = snapshot(w)
    r = atsg(*run_args(p, w / "out", "--render"))
    _check(w, ("out",), r, None, before)
    files = [f for f in snapshot(w / "out") if f.startswith("images" + os.sep)]
    assert len(files) == 1, files
    assert atsg("report", w / "out").code == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", HOSTILE_NAMES)
def test_part_names_stay_inside_out(name: str, tmp_path: Path) -> None:
    from atsg.synth.writer import bundled_products

    w = tmp_path / "w"
    w.mkdir()
    prod = yaml.safe_load(bundled_products()["stool"].read_text())
    text = yaml.safe_dump(prod, sort_keys=False).replace("leg", "LEG")
    prod = yaml.safe_load(text)
    renamed = json.loads(json.dumps(prod).replace('"LEG"', json.dumps(name)))
    product = write_yaml(w / "p.yaml", renamed)
    before = snapshot(w)
    r = atsg("synth", product, "--out", w / "out", "--dpi", "50")
    _check(w, ("out",), r, None, before)
    assert len([f for f in snapshot(w / "out") if f.startswith("templates" + os.sep)]) == len(prod["parts"])


def test_a_full_disk_is_one_line(tmp_path: Path) -> None:
    w = tmp_path / "w"
    w.mkdir()
    before = snapshot(w)
    r = atsg(*_build(CHAIR.catalog, CHAIR.detections, w / "out"), preexec=_no_big_files)
    _check(w, ("out",), r, ("File too large",), before)
    assert not (w / "out").exists()


