"""``atsg run`` from pixels to the ATSG on a generated manual with known truth, ``atsg eval`` against that
truth, and every bad detector input as a one-line error with exit code 2 and nothing written."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt
import pytest
from typer.testing import CliRunner

from atsg.cli import app
from atsg.detect.labelfmt import dump_coco
from atsg.io import atsg_json
from atsg.model import Detection, Image, Manual
from tests.test_detect import catalog, draw, onnx_model, paste, posed, v8_output, write_catalog
from tests.test_ingest import write_pdf

runner = CliRunner()
W, H = 1240, 1754
COUNTS = {"star": 1, "wheel": 4, "tube": 1, "plate": 1, "screw": 4}
UNITS = [[1, "insert", "star", "wheel"]] * 4 + [[2, "insert", "star", "tube"], [3, "place", "star", "plate"]] + \
    [[3, "screw", "star", "screw"]] * 4


def run_cli(*args: str | Path) -> tuple[int, str, str]:
    result = runner.invoke(app, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def arrow(c: npt.NDArray[np.uint8], a: tuple[int, int], b: tuple[int, int]) -> None:
    cv2.arrowedLine(c, a, b, 0, 2, cv2.LINE_AA, tipLength=0.05)


@cache
def manual_dir(root: Path) -> Path:
    """Draw a three-page manual (parts list; steps 1 and 2; step 3), its catalog and its truth.json."""
    folder = root / "cart"
    write_catalog(folder)
    pages = []
    truth_images: list[dict[str, Any]] = []

    def add(page: int, objects: list[tuple[str, tuple[int, int, int, int]]], kind: str) -> None:
        x1 = min(b[0] for _, b in objects) - 10
        y1 = min(b[1] for _, b in objects) - 10
        x2 = max(b[2] for _, b in objects) + 10
        y2 = max(b[3] for _, b in objects) + 10
        truth_images.append({"image": f"image-{len(truth_images) + 1}", "page": page, "region": [x1, y1, x2, y2],
                             "kind": kind, "objects": [{"label": k, "box": [b[0] - x1, b[1] - y1, b[2] - x1, b[3] - y1],
                                                        "visible": True, "inset": False} for k, b in objects]})

    c = np.full((H, W), 255, np.uint8)
    objects = []
    y = 120
    for kind, n in COUNTS.items():
        box = paste(c, draw(kind), 150, y)
        objects.append((kind, box))
        cv2.putText(c, f"{n}x", (box[2] + 40, (box[1] + box[3]) // 2), cv2.FONT_HERSHEY_SIMPLEX, 1.0, 0, 2, cv2.LINE_AA)
        y = box[3] + 70
    add(1, objects, "parts")
    pages.append(c)

    c = np.full((H, W), 255, np.uint8)
    cv2.putText(c, "1", (80, 130), cv2.FONT_HERSHEY_SIMPLEX, 2, 0, 4, cv2.LINE_AA)
    objects = [("star", paste(c, posed(draw("star"), 1.3), 330, 150))]
    for i in range(4):
        objects.append(("wheel", paste(c, posed(draw("wheel"), 0.8), 170 + 230 * i, 560)))
        arrow(c, (206 + 230 * i, 555), (460, 400))
    add(2, objects, "step")
    cv2.putText(c, "2", (80, 1000), cv2.FONT_HERSHEY_SIMPLEX, 2, 0, 4, cv2.LINE_AA)
    objects = [("star", paste(c, posed(draw("star"), 1.0, 1), 250, 1100)),
               ("tube", paste(c, posed(draw("tube"), 1.2), 720, 1050))]
    arrow(c, (710, 1150), (460, 1190))
    add(2, objects, "step")
    pages.append(c)

    c = np.full((H, W), 255, np.uint8)
    cv2.putText(c, "3", (80, 130), cv2.FONT_HERSHEY_SIMPLEX, 2, 0, 4, cv2.LINE_AA)
    objects = [("tube", paste(c, draw("tube"), 300, 300)),
               ("plate", paste(c, posed(draw("plate"), 1.5, 0, True), 500, 180))]
    for i in range(4):
        objects.append(("screw", paste(c, posed(draw("screw"), 1.0, 2), 520 + 70 * i, 480)))
    arrow(c, (480, 380), (380, 400))
    add(3, objects, "step")
    pages.append(c)

    write_pdf(folder / "manual.pdf", [np.repeat(p[:, :, None], 3, axis=2) for p in pages])
    (folder / "truth.json").write_text(json.dumps({"schema": "atsg-truth/1", "dpi": 150, "images": truth_images,
                                                   "units": UNITS}))
    return folder


@pytest.fixture(scope="module")
def cart(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return manual_dir(tmp_path_factory.mktemp("manual"))


@pytest.fixture(scope="module")
def ran(cart: Path) -> tuple[Path, int, str, str]:
    out = cart.parent / "run"
    code, stdout, stderr = run_cli("run", cart / "manual.pdf", "--catalog", cart / "catalog.yaml", "--out", out,
                                   "--no-render")
    return out, code, stdout, stderr


# The cart's 13 parts are all its template detector's candidates (none within 0.8 of a threshold besides):
# decoding takes them as they are.
DECODED_CART = "decoding: took 13 of 13 candidates, refused 0 above their threshold, took 0 below it\n"


def planned(out: Path, product: str, makespan: str) -> str:
    """Return the line ``atsg run`` prints for its cpsat plan on the dual-arm cell: exact, but for the idle
    times, which are the plan's own (cpsat's two threads may settle on another optimal plan)."""
    idle = json.loads((out / "plan.json").read_text())["metrics"]["idle"]
    return (f"{product} on dual-arm (fixture), cpsat: makespan {makespan} s, lower bound {makespan} s (ratio 1.000, "
            f"optimal); tool changes: left 0, right 0; idle: left {idle['left']:g} s, right {idle['right']:g} s; "
            "wrote plan.json, gantt.png, domain.pddl, problem.pddl, plan.pddl, plan.bt.xml, plan.csv\n")


@pytest.mark.slow  # the template detector on three pages (the `ran` fixture)
def test_run_goes_from_pixels_to_the_true_atsg(ran: tuple[Path, int, str, str]) -> None:
    out, code, stdout, stderr = ran
    assert (code, stderr) == (0, "")
    assert stdout == ("cart: 4 images (1 parts list), 18 detections, 10 units (10 from detections, 0 added by "
                      "the count check), consistent; wrote images/, overlays/, "
                      f"detections.json, decode.json, atsg.json, report.md to {out}\n{DECODED_CART}"
                      ) + planned(out, "cart", "87")
    graph = atsg_json.read(out / "atsg.json")
    assert [[u.image, u.motion, u.main, u.part] for u in graph.units] == UNITS


@pytest.mark.slow
def test_run_writes_images_overlays_and_detections_for_a_person_to_check(ran: tuple[Path, int, str, str]) -> None:
    out, *_ = ran
    names = ["page-001", "page-002-1", "page-002-2", "page-003"]
    assert sorted(p.stem for p in (out / "images").iterdir()) == names
    assert sorted(p.stem for p in (out / "overlays").iterdir()) == names
    dets = json.loads((out / "detections.json").read_text())
    assert [im["image"] for im in dets["images"]] == names
    assert [im["kind"] for im in dets["images"]] == ["parts", "step", "step", "step"]
    images = json.loads((out / "images.json").read_text())
    assert [im["step"] for im in images["images"]] == [None, 1, 2, 3]
    assert (out / "report.md").exists() and not (out / "atsg.svg").exists()


@pytest.mark.slow
def test_eval_scores_the_run_against_the_truth(ran: tuple[Path, int, str, str], cart: Path, tmp_path: Path) -> None:
    out, *_ = ran
    code, stdout, stderr = run_cli("eval", out, "--truth", cart / "truth.json", "--json", tmp_path / "e.json")
    assert (code, stdout, stderr) == (0, CART_DETECTIONS + "ATSG: 10 units vs 10 true: exact match\n"
                                      "corrections needed: none\n", "")
    figures = json.loads((tmp_path / "e.json").read_text())
    assert figures["atsg"] == {"exact": True, "same_units_per_image": True, "consistent": True, "units": 10,
                               "true_units": 10, "differences": [], "corrections": {}, "corrected": []}
    every = {k: {"label": k, "tp": COUNTS[k] * (2 if k in ("star", "tube") else 1), "fp": 0, "fn": 0,
                 "precision": 1.0, "recall": 1.0} for k in sorted(COUNTS)}  # the star and the tube twice
    assert figures["detection"]["classes"] == list(every.values())
    assert figures["detection"]["all"] == {"label": "all", "tp": 13, "fp": 0, "fn": 0, "precision": 1.0,
                                           "recall": 1.0}
    assert figures["step_map"] == {"1": 1, "2": 2, "3": 3}


# Every part of the three steps found, nothing else (the star and the tube are drawn in two steps each).
CART_DETECTIONS = "\n".join([
    "  Detection (assembly-step images, IoU 0.5)  ",
    "┏━━━━━━━┳━━━━┳━━━━┳━━━━┳━━━━━━━━━━━┳━━━━━━━━┓",
    "┃ type  ┃ TP ┃ FP ┃ FN ┃ precision ┃ recall ┃",
    "┡━━━━━━━╇━━━━╇━━━━╇━━━━╇━━━━━━━━━━━╇━━━━━━━━┩",
    "│ plate │  1 │  0 │  0 │      1.00 │   1.00 │",
    "│ screw │  4 │  0 │  0 │      1.00 │   1.00 │",
    "│ star  │  2 │  0 │  0 │      1.00 │   1.00 │",
    "│ tube  │  2 │  0 │  0 │      1.00 │   1.00 │",
    "│ wheel │  4 │  0 │  0 │      1.00 │   1.00 │",
    "│ all   │ 13 │  0 │  0 │      1.00 │   1.00 │",
    "└───────┴────┴────┴────┴───────────┴────────┘",
]) + "\n"


@pytest.mark.slow
def test_eval_lists_the_differences_and_exits_1(ran: tuple[Path, int, str, str], cart: Path, tmp_path: Path) -> None:
    out, *_ = ran
    truth = json.loads((cart / "truth.json").read_text())
    truth["units"] = truth["units"][:4] + truth["units"][5:]
    (tmp_path / "t.json").write_text(json.dumps(truth))
    assert run_cli("eval", out, "--truth", tmp_path / "t.json") == (
        1, CART_DETECTIONS + "ATSG: 10 units vs 9 true: differs\n  extra: image 2: insert star <- tube\n"
        "corrections needed: none\n", "")


@pytest.mark.slow
def test_the_run_detections_feed_the_labels_detector_and_give_the_same_atsg(ran: tuple[Path, int, str, str],
                                                                          cart: Path, tmp_path: Path) -> None:
    out, *_ = ran
    code, stdout, stderr = run_cli("run", cart / "manual.pdf", "--catalog", cart / "catalog.yaml", "--out",
                                   tmp_path / "o", "--detector", "labels", "--labels", out / "detections.json",
                                   "--no-render")
    assert (code, stderr) == (0, "")  # the image names are the run's own: no warning
    assert stdout == ("cart: 4 images (1 parts list), 18 detections, 10 units (10 from detections, 0 added by "
                      "the count check), consistent; wrote images/, overlays/, "
                      f"detections.json, decode.json, atsg.json, report.md to {tmp_path / 'o'}\n{DECODED_CART}"
                      ) + planned(tmp_path / "o", "cart", "87")
    assert atsg_json.read(tmp_path / "o/atsg.json").units == atsg_json.read(out / "atsg.json").units


@pytest.mark.slow  # renders the bundled PDF, plans with cpsat
def test_bundled_office_chair_manual_with_its_true_detections(tmp_path: Path) -> None:
    example = Path(__file__).resolve().parents[1] / "examples" / "office-chair-manual"
    if not (example / "truth-detections.json").exists():
        pytest.skip("the generated office chair manual is not bundled")
    code, _, stderr = run_cli("run", example / "manual.pdf", "--catalog", example / "catalog.yaml", "--out",
                              tmp_path / "o", "--detector", "labels", "--labels", example / "truth-detections.json",
                              "--no-render")
    assert code == 0, stderr
    assert run_cli("eval", tmp_path / "o", "--truth", example / "truth.json") == (0, CHAIR_TRUE_EVAL, "")


TRUTH_FAULT = "atsg: error: {}: not an atsg-truth/1 file: schema: Input should be 'atsg-truth/1' (and 1 more)\n"

# The true detections of the bundled chair: everything found; the caster step 4 hides is added by the count.
CHAIR_TRUE_EVAL = "\n".join([
    "    Detection (assembly-step images, IoU 0.5)     ",
    "┏━━━━━━━━━━━━┳━━━━┳━━━━┳━━━━┳━━━━━━━━━━━┳━━━━━━━━┓",
    "┃ type       ┃ TP ┃ FP ┃ FN ┃ precision ┃ recall ┃",
    "┡━━━━━━━━━━━━╇━━━━╇━━━━╇━━━━╇━━━━━━━━━━━╇━━━━━━━━┩",
    "│ back_rest  │  2 │  0 │  0 │      1.00 │   1.00 │",
    "│ base       │  3 │  0 │  0 │      1.00 │   1.00 │",
    "│ caster     │ 12 │  0 │  0 │      1.00 │   1.00 │",
    "│ cylinder   │  2 │  0 │  0 │      1.00 │   1.00 │",
    "│ screw      │  8 │  0 │  0 │      1.00 │   1.00 │",
    "│ seat       │  4 │  0 │  0 │      1.00 │   1.00 │",
    "│ seat_plate │  3 │  0 │  0 │      1.00 │   1.00 │",
    "│ all        │ 34 │  0 │  0 │      1.00 │   1.00 │",
    "└────────────┴────┴────┴────┴───────────┴────────┘",
    "ATSG: 17 units vs 17 true: exact match",
    "corrections needed: 1 added",
    "  added: caster (image 4): the catalog counts 5 caster, the units held 4: added ",
    "after the last caster unit",
]) + "\n"


@pytest.mark.slow  # the template detector on the bundled chair's four pages
def test_bundled_office_chair_manual_from_its_pixels(tmp_path: Path) -> None:
    # The whole chain with the default detector: pages rendered from the PDF, parts matched with the
    # templates cut from its parts list, the ATSG built and corrected: it must be the true one.
    example = Path(__file__).resolve().parents[1] / "examples" / "office-chair-manual"
    assert run_cli("run", example / "manual.pdf", "--catalog", example / "catalog.yaml", "--out", tmp_path / "o",
                   "--no-render", "--cell", "none") == (
        0, "office-chair: 7 images (1 parts list), 31 detections, 17 units (14 from detections, 3 added by the count "
        "check), consistent; wrote images/, overlays/, "
        f"detections.json, decode.json, atsg.json, report.md to {tmp_path / 'o'}\n"
        # decoding takes what the detector keeps on its own: 24 of its 59 candidates in the step images
        "decoding: took 24 of 59 candidates, refused 0 above their threshold, took 0 below it\n", "")
    assert run_cli("eval", tmp_path / "o", "--truth", example / "truth.json") == (0, CHAIR_PIXELS_EVAL, "")


# 23 of the 34 parts found and 1 false screw (a second, fitted at half the step's scale, is dropped by the
# detector); the count check removes it and adds the three casters
# step 4 missed, which gives the true ATSG.
CHAIR_PIXELS_EVAL = "\n".join([
    "    Detection (assembly-step images, IoU 0.5)     ",
    "┏━━━━━━━━━━━━┳━━━━┳━━━━┳━━━━┳━━━━━━━━━━━┳━━━━━━━━┓",
    "┃ type       ┃ TP ┃ FP ┃ FN ┃ precision ┃ recall ┃",
    "┡━━━━━━━━━━━━╇━━━━╇━━━━╇━━━━╇━━━━━━━━━━━╇━━━━━━━━┩",
    "│ back_rest  │  2 │  0 │  0 │      1.00 │   1.00 │",
    "│ base       │  2 │  0 │  1 │      1.00 │   0.67 │",
    "│ caster     │  5 │  0 │  7 │      1.00 │   0.42 │",
    "│ cylinder   │  2 │  0 │  0 │      1.00 │   1.00 │",
    "│ screw      │  8 │  1 │  0 │      0.89 │   1.00 │",
    "│ seat       │  2 │  0 │  2 │      1.00 │   0.50 │",
    "│ seat_plate │  2 │  0 │  1 │      1.00 │   0.67 │",
    "│ all        │ 23 │  1 │ 11 │      0.96 │   0.68 │",
    "└────────────┴────┴────┴────┴───────────┴────────┘",
    "ATSG: 17 units vs 17 true: exact match",
    "corrections needed: 3 added, 1 removed",
    "  removed: screw (image 6): the catalog counts 8 screw, the units held 9: ",
    "removed the weakest, latest one (image 6, detection 3, score 0.7051)",
    "  added: caster (image 4): the catalog counts 5 caster, the units held 2: added ",
    "after the last caster unit",
    "  added: caster (image 4): the catalog counts 5 caster, the units held 2: added ",
    "after the last caster unit",
    "  added: caster (image 4): the catalog counts 5 caster, the units held 2: added ",
    "after the last caster unit",
]) + "\n"


# --- bad input ----------------------------------------------------------------------------------------


def _coco_unknown(folder: Path) -> Path:
    data = dump_coco(Manual((Image("page-001", (Detection("star", 1.0, (0, 0, 5, 5)),)),)), {"page-001": (9, 9)},
                     catalog())
    data["categories"].append({"id": 99, "name": "sofa"})
    (folder / "coco.json").write_text(json.dumps(data))
    return folder / "coco.json"


# What follows "atsg: error: ", with {T} for the test's tmp_path.
@pytest.mark.parametrize(("case", "message"), [
    ("unknown-detector", "--detector: unknown detector 'magic'; choose from template, onnx, labels"),
    ("parts-pages", "--parts-pages: 'first' is not 'auto', 'none' or page numbers like 1,2"),
    ("missing-template", "{T}/cat/templates/wheel.png: template of 'wheel': no such file"),
    ("empty-template", "{T}/cat/templates/wheel.png: template of 'wheel': the file is empty"),
    ("not-a-detector", "{T}/m.onnx: not a YOLO detector: its output has shape [1, 10], not (1, 4 + classes, boxes) or "
                       "(1, boxes, 5 + classes) (class names from the catalog)"),
    ("class-count", "{T}/m.onnx: the model's output [1, 13, 40] is for 9 classes, but 5 class names were given (class "
                    "names from the catalog)"),
    ("no-model", "the onnx detector needs --model MODEL.onnx"),
    ("coco-unknown", "{T}/coco.json: COCO category 99 'sofa' is not a part type or alias of the catalog"),
    ("no-labels", "the labels detector needs --labels FILE_OR_FOLDER"),
])
def test_bad_detector_input_exits_2_with_one_line_and_writes_nothing(cart: Path, tmp_path: Path, case: str,
                                                                     message: str) -> None:
    cat = write_catalog(tmp_path / "cat")
    args: list[str | Path] = ["run", cart / "manual.pdf", "--catalog", cat, "--out", tmp_path / "out"]
    if case == "unknown-detector":
        args += ["--detector", "magic"]
    elif case == "parts-pages":
        args += ["--parts-pages", "first"]
    elif case == "missing-template":
        (tmp_path / "cat/templates/wheel.png").unlink()
    elif case == "empty-template":
        (tmp_path / "cat/templates/wheel.png").write_bytes(b"")
    elif case == "not-a-detector":
        args += ["--detector", "onnx", "--model", onnx_model(tmp_path / "m.onnx", np.zeros((1, 10), np.float32))]
    elif case == "class-count":
        args += ["--detector", "onnx", "--model", onnx_model(tmp_path / "m.onnx", v8_output(9, []))]
    elif case == "no-model":
        args += ["--detector", "onnx"]
    elif case == "coco-unknown":
        args += ["--detector", "labels", "--labels", _coco_unknown(tmp_path)]
    else:
        args += ["--detector", "labels"]
    assert run_cli(*args) == (2, "", f"atsg: error: {message.format(T=tmp_path)}\n")
    assert not (tmp_path / "out").exists()


def test_eval_of_a_folder_that_is_not_a_run_is_bad_input(cart: Path, tmp_path: Path) -> None:
    assert run_cli("eval", tmp_path, "--truth", cart / "truth.json") == (
        2, "", f"atsg: error: {tmp_path / 'images.json'}: no such file\n")
    (tmp_path / "t.json").write_text(json.dumps({"schema": "other"}))
    assert run_cli("eval", tmp_path, "--truth", tmp_path / "t.json") == (2, "", TRUTH_FAULT.format(tmp_path / "t.json"))
