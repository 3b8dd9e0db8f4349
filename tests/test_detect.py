"""Detectors on generated line art with known truth, the ONNX decoding on models built here, the label
readers' round trips, and every bad detector input as a one-line error.

The line-art helpers at the top (:func:`draw`, :func:`scene`) are shared with ``test_run.py``.
"""

from __future__ import annotations

import json
import pickle
from collections.abc import Sequence
from functools import cache
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt
import onnx
import pytest
from onnx import TensorProto, helper, numpy_helper

from atsg.catalog import Catalog, parse_catalog
from atsg.detect import DETECTORS, DetectorInput, detect_all
from atsg.detect.chamfer import Template
from atsg.detect.config import ChamferConfig, DetectorConfig, scale_ladder
from atsg.detect.labelfmt import (
    Labels,
    dump_coco,
    dump_labelme,
    dump_yolo,
    parse_coco,
    parse_labelme,
    parse_yolo,
)
from atsg.detect.labels import LabelsDetector, read_labels
from atsg.detect.nms import iou, nms, reading_order
from atsg.detect.onnx import create as create_onnx
from atsg.detect.template import TemplateDetector, calibrate
from atsg.detect.template import create as create_template
from atsg.detect.yolo import V5, V8, V8T, decode, layout, letterbox
from atsg.errors import DetectorError, LabelError
from atsg.ingest.model import InstructionImage, as_rgb
from atsg.ingest.pagekinds import classify
from atsg.io.detections import dump_detections
from atsg.model import Atsg, Correction, CorrectionKind, Detection, Image, Manual
from atsg.render.overlay import REMOVED, marks_for, overlay

Grey = npt.NDArray[np.uint8]
Truth = list[tuple[str, tuple[int, int, int, int]]]

# --- line art ---------------------------------------------------------------------------------------

KINDS = ("plate", "wheel", "screw", "star", "tube")


def _line(c: Grey, pts: Sequence[tuple[float, float]], closed: bool = True) -> None:
    cv2.polylines(c, [np.array(pts, np.int32)], closed, 0, 2, cv2.LINE_AA)


def draw(kind: str) -> Grey:
    """Return a part drawn as black outlines on white, as on a parts-list page."""
    if kind == "plate":
        c = np.full((100, 160), 255, np.uint8)
        cv2.rectangle(c, (5, 5), (154, 94), 0, 2, cv2.LINE_AA)
        for x, y in ((25, 25), (134, 25), (25, 74), (134, 74)):
            cv2.circle(c, (x, y), 7, 0, 2, cv2.LINE_AA)
        cv2.line(c, (5, 50), (40, 50), 0, 2, cv2.LINE_AA)
    elif kind == "wheel":
        c = np.full((110, 90), 255, np.uint8)
        cv2.circle(c, (45, 65), 38, 0, 2, cv2.LINE_AA)
        cv2.circle(c, (45, 65), 14, 0, 2, cv2.LINE_AA)
        cv2.rectangle(c, (39, 5), (51, 27), 0, 2, cv2.LINE_AA)
    elif kind == "screw":
        c = np.full((80, 30), 255, np.uint8)
        cv2.rectangle(c, (3, 3), (26, 14), 0, 2, cv2.LINE_AA)
        _line(c, [(10, 14), (10, 70), (15, 77), (20, 70), (20, 14)], closed=False)
        for y in range(22, 68, 8):
            cv2.line(c, (10, y), (20, y + 4), 0, 1, cv2.LINE_AA)
    elif kind == "star":
        c = np.full((200, 200), 255, np.uint8)
        pts = []
        for k in range(10):
            a = -np.pi / 2 + k * np.pi / 5
            r = 92 if k % 2 == 0 else 22
            pts.append((100 + r * np.cos(a), 100 + r * np.sin(a)))
        _line(c, pts)
        cv2.circle(c, (100, 100), 12, 0, 2, cv2.LINE_AA)
    elif kind == "tube":
        c = np.full((170, 60), 255, np.uint8)
        cv2.ellipse(c, (30, 14), (24, 9), 0, 0, 360, 0, 2, cv2.LINE_AA)
        cv2.line(c, (6, 14), (6, 150), 0, 2, cv2.LINE_AA)
        cv2.line(c, (54, 14), (54, 150), 0, 2, cv2.LINE_AA)
        cv2.ellipse(c, (30, 150), (24, 9), 0, 0, 180, 0, 2, cv2.LINE_AA)
    else:
        raise KeyError(kind)
    return c


def posed(img: Grey, scale: float, turns: int = 0, mirror: bool = False) -> Grey:
    h, w = img.shape
    interp = cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR
    g = cv2.resize(img, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=interp)
    if mirror:
        g = np.fliplr(g)
    return np.ascontiguousarray(np.rot90(g, turns))


def paste(canvas: Grey, part: Grey, x: int, y: int) -> tuple[int, int, int, int]:
    """Draw ``part`` onto ``canvas`` at (x, y); return the tight box of what was drawn."""
    h, w = part.shape
    canvas[y:y + h, x:x + w] = np.minimum(canvas[y:y + h, x:x + w], part)
    ink = np.argwhere(part < 170)
    (y0, x0), (y1, x1) = ink.min(0), ink.max(0)
    return (x + int(x0), y + int(y0), x + int(x1) + 1, y + int(y1) + 1)


def scene(seed: int, kinds: Sequence[str], size: tuple[int, int] = (640, 480),
          poses: bool = True) -> tuple[Grey, Truth]:
    """Return a step-like image: the parts at random scales (0.7-1.4) and right-angle poses, apart from
    each other, with a step number and arrows as clutter; and the true boxes."""
    rng = np.random.default_rng(seed)
    w_, h_ = size
    c = np.full((h_, w_), 255, np.uint8)
    truth: Truth = []
    taken: list[tuple[int, int, int, int]] = []
    for kind in kinds:
        for _ in range(300):
            s = float(np.exp(rng.uniform(np.log(0.7), np.log(1.4))))
            turns, mirror = (int(rng.integers(4)), bool(rng.integers(2))) if poses else (0, False)
            g = posed(draw(kind), s, turns, mirror)
            h, w = g.shape
            if w >= w_ - 30 or h >= h_ - 30:
                continue
            x, y = int(rng.integers(12, w_ - w - 12)), int(rng.integers(12, h_ - h - 12))
            box = (x, y, x + w, y + h)
            if any(not (box[2] + 10 < b[0] or b[2] + 10 < box[0] or box[3] + 10 < b[1] or b[3] + 10 < box[1])
                   for b in taken):
                continue
            taken.append(box)
            truth.append((kind, paste(c, g, x, y)))
            break
    cv2.putText(c, "3", (8, 40), cv2.FONT_HERSHEY_SIMPLEX, 1.2, 0, 3, cv2.LINE_AA)
    for _ in range(2):
        p = rng.integers(20, [w_ - 20, h_ - 20])
        q = p + rng.integers(-90, 90, 2)
        cv2.arrowedLine(c, (int(p[0]), int(p[1])), (int(q[0]), int(q[1])), 0, 2, cv2.LINE_AA, tipLength=0.15)
    return c, truth


def image_of(grey: Grey, name: str = "x") -> InstructionImage:
    h, w = grey.shape
    return InstructionImage.of(name, 1, (0, 0, w, h), as_rgb(grey))


def write_templates(folder: Path, kinds: Sequence[str] = KINDS) -> dict[str, Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for k in kinds:
        cv2.imwrite(str(folder / f"{k}.png"), np.pad(draw(k), 6, constant_values=255))
        out[k] = folder / f"{k}.png"
    return out


CATALOG_YAML = """product: cart
parts:
  star:  {role: body, rank: 5, count: 1, hand: gripper, templates: [templates/star.png]}
  tube:  {role: body, rank: 4, count: 1, hand: gripper, templates: [templates/tube.png]}
  plate: {role: body, rank: 3, count: 1, hand: gripper, templates: [templates/plate.png]}
  wheel: {role: body, rank: 2, count: 4, hand: gripper, templates: [templates/wheel.png]}
  screw: {role: fastener, rank: 1, count: 4, hand: wrench, templates: [templates/screw.png]}
actions:
  - {main: star, part: wheel, motion: insert}
  - {main: star, part: tube, motion: insert}
  - {main: "*", part: screw, motion: screw}
  - {main: "*", part: "*", motion: place}
"""


def write_catalog(folder: Path, text: str = CATALOG_YAML) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    write_templates(folder / "templates")
    (folder / "catalog.yaml").write_text(text)
    return folder / "catalog.yaml"


def catalog() -> Catalog:
    import yaml

    return parse_catalog(yaml.safe_load(CATALOG_YAML))


FAST = DetectorConfig(chamfer=ChamferConfig(scales=scale_ladder(0.6, 1.6)))


@cache
def detector() -> TemplateDetector:
    templates = tuple(Template.prepare(k, draw(k), FAST.chamfer) for k in KINDS)
    return TemplateDetector(templates, dict.fromkeys(KINDS, 0.7), FAST)


def score(found: Sequence[Sequence[Detection]], truths: Sequence[Truth]) -> tuple[float, float]:
    """Return precision and recall at IoU 0.5, same label."""
    tp = fp = fn = 0
    for dets, truth in zip(found, truths, strict=True):
        used: set[int] = set()
        for d in sorted(dets, key=lambda d: -d.score):
            assert d.box is not None
            hit = [j for j, (k, b) in enumerate(truth) if k == d.label and j not in used
                   and iou(d.box, tuple(float(v) for v in b)) >= 0.5]  # type: ignore[arg-type]
            if hit:
                used.add(hit[0])
                tp += 1
            else:
                fp += 1
        fn += len(truth) - len(used)
    return tp / max(1, tp + fp), tp / max(1, tp + fn)


# --- the template detector ----------------------------------------------------------------------------

SCENES = ((1, ("plate", "wheel", "screw", "star")), (2, ("tube", "screw", "wheel", "plate")),
          (3, ("star", "tube", "screw", "screw")))


@cache
def scenes() -> list[tuple[Grey, Truth]]:
    return [scene(seed, kinds) for seed, kinds in SCENES]


@cache
def found_by_template() -> list[tuple[Detection, ...]]:
    return [detector()(image_of(g)) for g, _ in scenes()]


def test_template_detector_finds_parts_at_other_scales_rotated_and_mirrored() -> None:
    precision, recall = score(found_by_template(), [t for _, t in scenes()])
    assert precision >= 0.8 and recall >= 0.9, (precision, recall)


def test_the_score_tells_a_broken_detector_from_a_working_one() -> None:
    # The same machinery with each template under another part's name must fail the thresholds above.
    swapped = zip(KINDS, KINDS[1:] + KINDS[:1], strict=True)
    templates = tuple(Template.prepare(k, draw(j), FAST.chamfer) for k, j in swapped)
    broken = TemplateDetector(templates, dict.fromkeys(KINDS, 0.7), FAST)
    found = [broken(image_of(g)) for g, _ in scenes()[:1]]
    precision, recall = score(found, [scenes()[0][1]])
    assert precision < 0.5 and recall < 0.5


def test_template_detections_are_in_reading_order_with_tight_boxes_and_scores() -> None:
    for dets in found_by_template():
        centres = [((d.box[1] + d.box[3]) / 2, (d.box[0] + d.box[2]) / 2) for d in dets if d.box]
        assert centres == sorted(centres)
        assert all(0.0 <= d.score <= 1.0 for d in dets)


def test_a_blank_image_has_no_detections() -> None:
    assert detector()(image_of(np.full((200, 300), 255, np.uint8))) == ()


def test_the_template_detector_pickles_for_worker_processes() -> None:
    g, _ = scenes()[0]
    again = pickle.loads(pickle.dumps(detector()))
    assert again(image_of(g)) == found_by_template()[0]


@pytest.mark.slow  # spawns two worker processes
def test_two_jobs_give_the_same_detections_as_one() -> None:
    images = [image_of(g, f"i{k}") for k, (g, _) in enumerate(scenes()[:2])]
    done: list[int] = []
    assert detect_all(detector(), images, jobs=2, done=done.append) == found_by_template()[:2]
    assert sorted(done) == [0, 1]


def test_calibration_raises_the_threshold_of_a_type_that_fits_inside_another(tmp_path: Path) -> None:
    # A "bracket" that is the left third of the plate's drawing fits inside the plate perfectly: it needs a
    # clearer match, raised to the cap (0.75); the plate and the star fit inside nothing and keep the base.
    plate = draw("plate")
    bracket = plate[:, : plate.shape[1] // 3 + 4]
    labels = ("plate", "bracket", "star")
    templates = tuple(Template.prepare(k, g, FAST.chamfer) for k, g in zip(labels, (plate, bracket, draw("star")),
                                                                       strict=True))
    det = TemplateDetector(templates, dict.fromkeys(labels, 0.5), FAST)
    assert calibrate(det, 0.5) == {"plate": 0.5, "bracket": 0.75, "star": 0.5}
    assert det.thresholds == dict.fromkeys(labels, 0.5)  # calibrating leaves the detector's own as they were
    # The test catalog: the screw and the tube partly fit other parts' drawings, so each is raised a little
    # above the base (not to the cap: they fit less well than the bracket); the plate, wheel and star keep it.
    cat_path = write_catalog(tmp_path)
    cat = parse_catalog(__import__("yaml").safe_load(cat_path.read_text()))
    made = create_template(DetectorInput(cat, cat_path), FAST)
    assert {k for k, v in made.thresholds.items() if v != 0.5} == {"screw", "tube"}
    assert 0.5 < made.thresholds["tube"] < made.thresholds["screw"] < 0.75
    assert set(made.thresholds) == set(KINDS)
    fixed = create_template(DetectorInput(cat, cat_path, threshold=0.6), FAST)
    assert fixed.thresholds == dict.fromkeys(KINDS, 0.6)


@pytest.mark.parametrize("fault", ["missing", "empty", "blank", "garbage"])
def test_a_bad_template_is_a_one_line_error_naming_the_file(tmp_path: Path, fault: str) -> None:
    cat_path = write_catalog(tmp_path)
    target = tmp_path / "templates" / "wheel.png"
    if fault == "missing":
        target.unlink()
    elif fault == "empty":
        target.write_bytes(b"")
    elif fault == "blank":
        cv2.imwrite(str(target), np.full((40, 40), 255, np.uint8))
    else:
        target.write_bytes(b"not a png at all")
    with pytest.raises(DetectorError) as err:
        create_template(DetectorInput(catalog(), cat_path), FAST)
    assert str(target) in str(err.value) and "\n" not in str(err.value)
    assert "wheel" in str(err.value)


def test_a_catalog_without_templates_cannot_feed_the_template_detector() -> None:
    bare = parse_catalog({"product": "p", "parts": {"a": {"role": "body", "rank": 1, "count": 1, "hand": "h"}},
                          "actions": [{"main": "*", "part": "*", "motion": "m"}]})
    with pytest.raises(DetectorError, match="templates"):
        create_template(DetectorInput(bare))


def test_registry_names_the_three_detectors() -> None:
    assert set(DETECTORS) == {"template", "onnx", "labels"}


# --- NMS and order ------------------------------------------------------------------------------------


def test_nms_keeps_the_best_of_overlapping_boxes() -> None:
    boxes = np.array([[0, 0, 10, 10], [1, 1, 11, 11], [20, 20, 30, 30]], np.float32)
    assert nms(boxes, np.array([0.5, 0.9, 0.7], np.float32), 0.5) == [1, 2]
    assert iou((0, 0, 10, 10), (5, 0, 15, 10)) == pytest.approx(1 / 3)
    assert iou((0, 0, 1, 1), (2, 2, 3, 3)) == 0.0


def test_reading_order_is_top_to_bottom_then_left_to_right() -> None:
    dets = [Detection("b", 1, (50, 0, 60, 10)), Detection("c", 1, (0, 50, 10, 60)), Detection("a", 1, (0, 0, 10, 10)),
            Detection("z")]
    assert [d.label for d in reading_order(dets)] == ["a", "b", "c", "z"]


# --- ONNX ---------------------------------------------------------------------------------------------


def onnx_model(path: Path, out: npt.NDArray[np.float32], size: tuple[int, int] = (64, 64),
               names: Sequence[str] | None = None, task: str | None = None) -> Path:
    """Write a YOLO-shaped ONNX model: its output is ``out`` (plus nothing times the input, so the graph
    does read its input), built with the onnx helper API."""
    w, h = size
    graph = helper.make_graph(
        [helper.make_node("ReduceMean", ["images"], ["m"], axes=[1, 2, 3], keepdims=0),
         helper.make_node("Mul", ["m", "zero"], ["z"]),
         helper.make_node("Add", ["raw", "z"], ["output0"])],
        "yolo",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, h, w])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, list(out.shape))],
        initializer=[numpy_helper.from_array(out.astype(np.float32), "raw"),
                     numpy_helper.from_array(np.zeros(1, np.float32), "zero")])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    for key, value in (("names", None if names is None else repr(dict(enumerate(names)))), ("task", task)):
        if value is not None:
            entry = model.metadata_props.add()
            entry.key, entry.value = key, value
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path


Row = tuple[float, float, float, float, int, float]


def v8_output(nc: int, rows: Sequence[Row], n: int = 40) -> npt.NDArray[np.float32]:
    out = np.zeros((1, 4 + nc, n), np.float32)
    for i, (cx, cy, w, h, c, s) in enumerate(rows):
        out[0, :4, i] = (cx, cy, w, h)
        out[0, 4 + c, i] = s
    return out


WIDE = image_of(np.full((64, 128), 255, np.uint8))  # letterboxed into 64 x 64: scale 0.5, 16 px bands


def test_onnx_v8_boxes_come_back_in_image_pixels_after_nms(tmp_path: Path) -> None:
    cat = catalog()
    nc = len(cat.names)
    out = v8_output(nc, [(32, 32, 16, 16, 1, 0.9), (33, 32, 16, 16, 1, 0.8), (10, 30, 8, 8, 4, 0.6),
                         (50, 50, 4, 4, 0, 0.1)])
    det = create_onnx(DetectorInput(cat, model=onnx_model(tmp_path / "m.onnx", out)))
    assert det.kind == V8 and det.names == cat.names
    assert det(WIDE) == (Detection(cat.names[4], 0.6, (12.0, 20.0, 28.0, 36.0)),
                         Detection(cat.names[1], 0.9, (48.0, 16.0, 80.0, 48.0)))
    assert pickle.loads(pickle.dumps(det))(WIDE) == det(WIDE)


def test_onnx_v5_multiplies_objectness_and_class_score(tmp_path: Path) -> None:
    cat = catalog()
    nc = len(cat.names)
    out = np.zeros((1, 6, 5 + nc), np.float32)
    out[0, 0, :5] = (32, 32, 16, 16, 0.5)
    out[0, 0, 5 + 2] = 0.9
    out[0, 1, :5] = (10, 10, 4, 4, 0.2)  # 0.2 * 0.9 falls under the default threshold
    out[0, 1, 5 + 3] = 0.9
    det = create_onnx(DetectorInput(cat, model=onnx_model(tmp_path / "m.onnx", out)))
    assert det.kind == V5
    assert det(WIDE) == (Detection(cat.names[2], 0.45, (48.0, 16.0, 80.0, 48.0)),)


def test_onnx_class_names_come_from_the_metadata_and_may_be_aliases(tmp_path: Path) -> None:
    cat = catalog()
    order = ["screw", "wheel", "plate", "tube", "star"]
    out = np.transpose(v8_output(5, [(32, 32, 16, 16, 0, 0.7)]), (0, 2, 1)).copy()  # a transposed export
    det = create_onnx(DetectorInput(cat, model=onnx_model(tmp_path / "m.onnx", out, names=order)))
    assert det.kind == V8T and det.names == tuple(order)
    assert det(WIDE)[0].label == "screw"


def test_yolo_layouts_and_letterbox() -> None:
    assert layout((1, 11, 8400), 7) == V8
    assert layout((1, 25200, 12), 7) == V5
    assert layout((1, 8400, 11), 7) == V8T
    tensor, fit = letterbox(np.zeros((100, 200, 3), np.uint8), (64, 64))
    assert tensor.shape == (1, 3, 64, 64) and fit.scale == pytest.approx(0.32) and fit.pad_y == 16
    assert decode(np.zeros((1, 11, 0), np.float32), V8, 7, fit) == []


@pytest.mark.parametrize(("case", "message"), [
    ("classes", "is for 9 classes, but 5 class names were given"),
    ("classifier", "not a YOLO detector"),
    ("segment", "task is 'segment'"),
    ("garbage", "not a readable ONNX model"),
    ("unknown-name", "'person' is not a part type"),
    ("input", "not an image detector"),
])
def test_an_onnx_that_is_not_our_detector_is_a_one_line_error(tmp_path: Path, case: str, message: str) -> None:
    path = tmp_path / "m.onnx"
    if case == "classes":
        onnx_model(path, v8_output(9, []))
    elif case == "classifier":
        onnx_model(path, np.zeros((1, 10), np.float32))
    elif case == "segment":
        onnx_model(path, v8_output(5, []), task="segment")
    elif case == "garbage":
        path.write_bytes(b"\x00\x01 certainly not protobuf")
    elif case == "unknown-name":
        onnx_model(path, v8_output(5, []), names=["person", "wheel", "plate", "tube", "star"])
    else:
        graph = helper.make_graph([helper.make_node("Identity", ["x"], ["y"])], "g",
                                  [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 9])],
                                  [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, 9])])
        m = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
        m.ir_version = 8
        onnx.save(m, str(path))
    with pytest.raises(DetectorError) as err:
        create_onnx(DetectorInput(catalog(), model=path))
    assert message in str(err.value) and str(path) in str(err.value) and "\n" not in str(err.value)


# --- labels -------------------------------------------------------------------------------------------


def sample_manual() -> Manual:
    return Manual((Image("page-001", (Detection("star", 0.9, (10.0, 20.0, 110.0, 120.0)),
                                      Detection("screw", 0.5, (200.0, 30.0, 220.0, 90.0)))),
                   Image("page-002", (Detection("wheel", 1.0, (5.0, 5.0, 50.0, 60.0)),))), "m")


SIZES = {"page-001": (400, 300), "page-002": (200, 100)}


def _boxes(dets: Sequence[Detection]) -> list[tuple[str, float, tuple[float, ...]]]:
    return [(d.label, round(d.score, 3), tuple(round(v, 2) for v in d.box or ())) for d in dets]


def test_label_readers_round_trip(tmp_path: Path) -> None:
    cat, manual = catalog(), sample_manual()
    want = {im.name: _boxes(im.detections) for im in manual.images}
    coco = parse_coco(json.loads(json.dumps(dump_coco(manual, SIZES, cat))), cat)
    assert {k: _boxes(v.detections) for k, v in coco.items()} == want
    for im in manual.images:
        w, h = SIZES[im.name]
        yolo = parse_yolo(dump_yolo(im.detections, (w, h), cat.names), cat.names, cat)
        assert yolo.normalized
        back = [Detection(d.label, d.score, (d.box[0] * w, d.box[1] * h, d.box[2] * w, d.box[3] * h))
                for d in yolo.detections if d.box]
        assert _boxes(back) == want[im.name]
        name, lm = parse_labelme(json.loads(json.dumps(dump_labelme(im.name, im.detections, (w, h)))), cat)
        assert name == im.name and _boxes(lm.detections) == want[im.name]
    (tmp_path / "d.json").write_text(json.dumps(dump_detections(manual)))
    ours = read_labels(tmp_path / "d.json", cat)
    assert {k: _boxes(v.detections) for k, v in ours.items()} == want


def test_label_files_and_folders_are_told_apart(tmp_path: Path) -> None:
    cat, manual = catalog(), sample_manual()
    (tmp_path / "coco.json").write_text(json.dumps(dump_coco(manual, SIZES, cat)))
    assert set(read_labels(tmp_path / "coco.json", cat)) == {"page-001", "page-002"}
    yolo = tmp_path / "yolo"
    yolo.mkdir()
    for im in manual.images:
        (yolo / f"{im.name}.txt").write_text(dump_yolo(im.detections, SIZES[im.name], cat.names))
    with pytest.raises(DetectorError, match="class list"):
        read_labels(yolo, cat)
    (yolo / "classes.txt").write_text("\n".join(cat.names))
    labels = read_labels(yolo, cat)
    assert labels["page-002"].normalized and labels["page-002"].detections[0].label == "wheel"
    lm = tmp_path / "labelme"
    lm.mkdir()
    for im in manual.images:
        (lm / f"{im.name}.json").write_text(json.dumps(dump_labelme(im.name, im.detections, SIZES[im.name])))
    assert _boxes(read_labels(lm, cat)["page-001"].detections) == _boxes(manual.images[0].detections)
    # Normalised YOLO boxes are scaled to the instruction image they name.
    det = LabelsDetector(labels, "yolo")
    found = det(InstructionImage.of("page-002", 2, (0, 0, 200, 100), np.zeros((100, 200, 3), np.uint8)))
    assert _boxes(found) == _boxes(manual.images[1].detections)


def test_page_labels_are_shared_out_to_the_page_instruction_images() -> None:
    det = LabelsDetector({"page-001": labels_of(sample_manual().images[0].detections)}, "x")
    left = InstructionImage.of("page-001-1", 1, (0, 0, 150, 300), np.zeros((300, 150, 3), np.uint8), None, "page-001")
    right = InstructionImage.of("page-001-2", 1, (150, 0, 400, 300), np.zeros((300, 250, 3), np.uint8), None,
                                "page-001")
    assert _boxes(det(left)) == [("star", 0.9, (10.0, 20.0, 110.0, 120.0))]
    assert _boxes(det(right)) == [("screw", 0.5, (50.0, 30.0, 70.0, 90.0))]
    assert det.check([left, right]) == []


def labels_of(dets: tuple[Detection, ...]) -> Labels:
    return Labels(dets)


def test_labels_for_other_image_names_match_in_order_or_fail() -> None:
    det = LabelsDetector({"a": labels_of(()), "b": labels_of((Detection("tube", 1.0, (1, 1, 5, 5)),))}, "l.json")
    ims = [InstructionImage.of(f"page-00{k}", k, (0, 0, 9, 9), np.zeros((9, 9, 3), np.uint8)) for k in (1, 2)]
    assert "in order" in det.check(ims)[0]
    assert det(ims[1])[0].label == "tube"
    with pytest.raises(DetectorError, match="no label names an image"):
        LabelsDetector({"a": labels_of(())}, "l.json").check(ims)


@pytest.mark.parametrize(("data", "message"), [
    ({"images": [{"id": 1, "file_name": "a.png"}], "annotations": [], "categories": [{"id": 1, "name": "chair"}]},
     "COCO category 1 'chair' is not a part type"),
    ({"images": [{"id": 1, "file_name": "a.png"}],
      "annotations": [{"image_id": 1, "category_id": 7, "bbox": [0, 0, 1, 1]}],
      "categories": [{"id": 1, "name": "star"}]}, "category_id 7 is not among the categories"),
    ([{"image_id": 1, "category_id": 1, "bbox": [0, 0, 1, 1]}], "results list has no categories"),
    ({"shapes": [{"label": "sofa", "points": [[0, 0], [1, 1]]}]}, "labelme label 'sofa'"),
    ({"hello": 1}, "not a label file"),
])
def test_bad_label_files_are_one_line_errors_naming_the_file(tmp_path: Path, data: object, message: str) -> None:
    path = tmp_path / "labels.json"
    path.write_text(json.dumps(data))
    with pytest.raises(DetectorError) as err:
        read_labels(path, catalog())
    assert message in str(err.value) and str(path) in str(err.value) and "\n" not in str(err.value)


def test_our_detections_format_with_an_unknown_label_is_a_label_error(tmp_path: Path) -> None:
    path = tmp_path / "d.json"
    path.write_text(json.dumps({"images": [{"image": "a", "detections": ["sofa"]}]}))
    with pytest.raises(LabelError, match="sofa"):
        read_labels(path, catalog())


def test_yolo_lines_are_checked() -> None:
    with pytest.raises(DetectorError, match="line 2: class 9 is not in the class list"):
        parse_yolo("0 0.5 0.5 0.1 0.1\n9 0.5 0.5 0.1 0.1\n", catalog().names, catalog())
    with pytest.raises(DetectorError, match="line 1: expected"):
        parse_yolo("0 0.5\n", catalog().names, catalog())


# --- parts lists and overlays -------------------------------------------------------------------------


def test_a_leading_page_showing_most_types_once_is_the_parts_list_and_is_joined_into_one_image() -> None:
    cat = catalog()
    white = np.full((90, 90, 3), 255, np.uint8)
    page1 = [InstructionImage.of(f"page-001-{k}", 1, (k * 100, 0, k * 100 + 90, 90), white, None, "page-001")
             for k in range(3)]
    step = InstructionImage.of("page-002", 2, (0, 0, 90, 90), np.full((90, 90, 3), 255, np.uint8), None, "page-002")
    found = [(Detection("star", 1, (1, 1, 9, 9)),), (Detection("tube", 1, (1, 1, 9, 9)), Detection("plate")),
             (Detection("wheel", 1, (1, 1, 9, 9)),),
             (Detection("star"), Detection("wheel"), Detection("wheel"), Detection("screw"))]
    images, dets, kinds = classify([*page1, step], found, cat)
    assert kinds == ["parts", "step"] and [im.name for im in images] == ["page-001", "page-002"]
    assert images[0].region == (0, 0, 290, 90) and images[0].pixels.shape == (90, 290, 3)
    assert [d.box for d in dets[0] if d.label == "wheel"] == [(201, 1, 209, 9)]
    _, _, kinds = classify([*page1, step], found, cat, auto=False)
    assert kinds == ["step"] * 4
    _, _, kinds = classify([*page1, step], found, cat, auto=False, parts_pages=frozenset({2}))
    assert kinds == ["step", "step", "step", "parts"]


def test_overlay_draws_boxes_and_marks_a_count_removed_part_in_red() -> None:
    import io

    from PIL import Image as PILImage

    from atsg.method import build

    cat = catalog()
    wheels = tuple(Detection("wheel", 0.3 if k == 2 else 0.8, (120.0, 10.0 + 35 * k, 150.0, 40.0 + 35 * k))
                   for k in range(5))
    steps = (Detection("star", 0.9, (10, 10, 100, 100)), *wheels)
    graph: Atsg = build(cat, Manual((Image("a", steps),)))
    removed: list[Correction] = [c for c in graph.corrections if c.kind is CorrectionKind.REMOVED]
    assert len(removed) == 1
    marks, lines = marks_for(graph, 1, steps)
    assert [m.colour for m in marks] == [marks[0].colour, *(REMOVED if k == 2 else marks[0].colour for k in range(5))]
    assert marks[3].note == "removed (count)" and any(line.startswith("count-added") for line in lines)
    png = overlay(np.full((200, 200, 3), 255, np.uint8), steps, marks, lines)
    pic = np.asarray(PILImage.open(io.BytesIO(png)).convert("RGB"))
    assert pic.shape[1] == 200 and pic.shape[0] > 200  # the lines are listed in a strip underneath
    # Each box's left edge, half-way down (clear of the labels above the boxes), in its mark's colour:
    # the star's and the wheels' own, the removed wheel's red.
    for d, m in zip(steps, marks, strict=True):
        assert d.box is not None
        x1, y1, _, y2 = (round(v) for v in d.box)
        assert tuple(pic[(y1 + y2) // 2, x1]) == m.colour, (d, m)
    assert tuple(pic[95, 120]) == REMOVED != marks[0].colour
    plain = np.asarray(PILImage.open(io.BytesIO(overlay(np.full((50, 60), 255, np.uint8), ()))).convert("RGB"))
    assert plain.shape == (50, 60, 3) and (plain == 255).all()
