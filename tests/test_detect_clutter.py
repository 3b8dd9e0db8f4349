"""What keeps the template detector from taking clutter for parts: marks (the step number, dashes) left out
of the matching, and matches explained away by the parts drawn over them.

Each on a tiny drawing or detection list made here; the whole chain is checked on the bundled manual in
``test_run.py``.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from atsg.detect import DetectorInput
from atsg.detect.callouts import callouts, inside
from atsg.detect.chamfer import Template
from atsg.detect.config import DetectorConfig
from atsg.detect.explain import drawn_to_scale, explain_away
from atsg.detect.marks import line_art, marks
from atsg.detect.search import Hit, Scene, oriented_at
from atsg.detect.template import TemplateDetector, create, to_scale
from atsg.ingest import instruction_images
from atsg.io.catalog import read_catalog
from atsg.model import Detection
from tests.test_detect import FAST, detector, draw, image_of, paste

CFG = DetectorConfig()

# --- marks ---------------------------------------------------------------------------------------------


def _page() -> tuple[np.ndarray, dict[str, tuple[int, int, int, int]]]:
    c = np.full((240, 320), 255, np.uint8)
    cv2.putText(c, "1", (10, 45), cv2.FONT_HERSHEY_SIMPLEX, 1.3, 0, 6, cv2.LINE_AA)  # the bold step number
    cv2.rectangle(c, (120, 60), (290, 200), 0, 2)  # a part's outline
    for y in range(20, 230, 11):  # a dashed insertion path crossing it
        cv2.line(c, (200, y), (200, y + 6), 0, 1)
    cv2.circle(c, (140, 80), 5, 0, -1)  # a filled hole on the part
    cv2.rectangle(c, (60, 150), (71, 185), 0, -1)  # small hardware drawn solid, away from the corner
    return c, {"digit": (5, 10, 45, 50)}


def test_marks_are_the_step_number_in_the_corner_and_the_dashes_not_the_outlines() -> None:
    grey, where = _page()
    ink = grey < 170
    m = marks(ink, CFG.marks, 150)
    x0, y0, x1, y1 = where["digit"]
    assert m[y0:y1, x0:x1].sum() == ink[y0:y1, x0:x1].sum()  # the whole digit
    assert m[20:58, 200].any() and m[205:230, 200].any()  # dashes above and below the part
    assert not m[60:200, 119:122].any() and not m[199:202, 130:280].any()  # the outline's edges
    assert not m[80, 140] and not m[150:186, 60:72].any()  # solid, but not a step number
    assert not (line_art(ink, CFG.marks, 150) & m).any() and (line_art(ink, CFG.marks, 150) | m).sum() == ink.sum()


def test_a_lone_short_stroke_and_a_part_drawn_with_thick_lines_are_kept() -> None:
    c = np.full((400, 400), 255, np.uint8)
    cv2.line(c, (20, 20), (20, 30), 0, 1)  # one short stroke, nothing like it close by
    cv2.circle(c, (60, 60), 45, 0, 6)  # an enlarged drawing in the corner: bold lines, but many strokes wide
    ink = c < 170
    assert not marks(ink, CFG.marks, 150).any()


# --- explaining away -----------------------------------------------------------------------------------


def test_screws_drawn_over_a_plate_no_longer_count_against_it() -> None:
    det = detector()
    canvas = np.full((300, 360), 255, np.uint8)
    paste(canvas, draw("plate"), 100, 100)
    for x in (115, 205):  # two screws standing on the plate, inside its outline
        paste(canvas, draw("screw"), x, 110)
    scene = Scene(np.pad(canvas, 8, constant_values=255), FAST)
    thresholds = det.thresholds
    candidates = det.hits(scene, floor=0.6)
    plate = max((h for h in candidates if det.templates[h.template].label == "plate"), key=lambda h: h.score)
    pose = det.pose_of(plate, 150)
    assert pose is not None
    alone = oriented_at(scene, pose, round(plate.box[0]) - pose.pad, round(plate.box[1]) - pose.pad)
    kept = explain_away(scene, candidates, lambda h: det.templates[h.template].label, thresholds,
                        lambda h: det.pose_of(h, 150), 0.5, CFG.explain)
    labels = sorted(det.templates[h.template].label for h in kept)
    assert labels.count("screw") == 2 and "plate" in labels
    final = next(h for h in kept if det.templates[h.template].label == "plate")
    assert final.score > alone + 0.02


def test_the_template_detector_finds_the_plate_under_its_screws() -> None:
    # Four screws on the plate: alone the plate scores about 0.64, under its threshold of 0.7; once the
    # screws explain their own lines it is found.
    det = detector()
    canvas = np.full((300, 360), 255, np.uint8)
    paste(canvas, draw("plate"), 100, 100)
    for x in (110, 150, 190, 225):
        paste(canvas, draw("screw"), x, 110)
    scene = Scene(np.pad(canvas, 8, constant_values=255), FAST)
    alone = max(h.score for h in det.hits(scene, floor=0.6) if det.templates[h.template].label == "plate")
    assert alone < det.thresholds["plate"]
    found = det(image_of(canvas))
    assert sorted(d.label for d in found) == ["plate", "screw", "screw", "screw", "screw"]


def test_a_match_reading_lines_another_part_explains_is_not_kept() -> None:
    # A "bracket" template that is the left third of the plate's drawing fits the plate perfectly, but
    # every line it explains is the plate's: once the plate is kept, it is no new part.
    plate = draw("plate")
    bracket = plate[:, : plate.shape[1] // 3 + 4]
    det = TemplateDetector((Template.prepare("plate", plate, FAST.chamfer),
                            Template.prepare("bracket", bracket, FAST.chamfer)), {"plate": 0.7, "bracket": 0.7}, FAST)
    canvas = np.full((260, 320), 255, np.uint8)
    paste(canvas, plate, 80, 80)
    scene = Scene(np.pad(canvas, 8, constant_values=255), FAST)
    assert any(det.templates[h.template].label == "bracket" and h.score >= 0.7 for h in det.hits(scene))
    assert [d.label for d in det(image_of(canvas))] == ["plate"]


# --- one camera, one scale -------------------------------------------------------------------------------


def _hit(label: int, scale: float, score: float, side: float) -> Hit:
    return Hit((0.0, 0.0, side, side), score, label, scale, (0, False))


def test_a_fastener_drawn_far_smaller_than_the_image_s_parts_is_dropped_a_body_is_not() -> None:
    names = ("plate", "screw")
    label = lambda h: names[h.template]  # noqa: E731
    thresholds = {"plate": 0.5, "screw": 0.6}
    plate = _hit(0, 1.0, 0.8, 100)  # the image's scale: 1.0, read off its largest drawing
    screw = _hit(1, 0.95, 0.7, 10)
    tiny = _hit(1, 0.6, 0.9, 6)  # a screw at 0.6 of the image's scale: its template fitted to other lines
    weak_tiny = _hit(1, 0.6, 0.5, 6)  # ... below its threshold too (a candidate for decoding)
    small_plate = _hit(0, 0.5, 0.55, 50)  # a body at the wrong size is most often a real part, poorly boxed
    hits = [plate, tiny, screw, weak_tiny, small_plate]
    kept = drawn_to_scale(hits, label, thresholds, frozenset({"screw"}), CFG.explain)
    assert kept == [plate, screw, small_plate]
    assert drawn_to_scale(hits, label, thresholds, frozenset(), CFG.explain) == hits  # no fastener named
    # Within the factor, a smaller fastener stays: 0.7 of the image's scale.
    assert drawn_to_scale([plate, _hit(1, 0.7, 0.9, 7)], label, thresholds, frozenset({"screw"}), CFG.explain)[1:]
    # The scale is the area-weighted median of the sure matches: many tiny screws do not outvote the plate.
    many = [plate, *(_hit(1, 0.6, 0.9, 6) for _ in range(5))]
    assert drawn_to_scale(many, label, thresholds, frozenset({"screw"}), CFG.explain) == [plate]


def test_the_template_detector_drops_a_screw_drawn_at_half_the_step_s_scale() -> None:
    from tests.test_detect import posed

    templates = tuple(Template.prepare(k, draw(k), FAST.chamfer) for k in ("plate", "screw"))
    canvas = np.full((300, 420), 255, np.uint8)
    paste(canvas, draw("plate"), 30, 60)
    paste(canvas, draw("screw"), 240, 60)
    paste(canvas, posed(draw("screw"), 0.6), 340, 120)
    found = TemplateDetector(templates, {"plate": 0.6, "screw": 0.6}, FAST)(image_of(canvas))
    assert sorted(d.label for d in found) == ["plate", "screw", "screw"]  # found, when nothing is a fastener
    found = TemplateDetector(templates, {"plate": 0.6, "screw": 0.6}, FAST,
                             fasteners=frozenset({"screw"}))(image_of(canvas))
    assert sorted(d.label for d in found) == ["plate", "screw"]
    box = next(d for d in found if d.label == "screw").box
    assert box is not None and box[0] < 300  # the one drawn to the step's scale


# --- callouts ------------------------------------------------------------------------------------------


def _callout_page() -> np.ndarray:
    """A step with a wheel, and a callout repeating it larger: a rounded frame standing apart, a leader
    line from a circle on the wheel, and the count "4x" inside."""
    c = np.full((420, 640), 255, np.uint8)
    paste(c, draw("wheel"), 60, 200)
    cv2.circle(c, (105, 265), 22, 0, 2)
    cv2.line(c, (127, 262), (380, 150), 0, 2)
    x1, y1, x2, y2, r = 380, 40, 600, 330, 12
    for a, b in (((x1 + r, y1), (x2 - r, y1)), ((x1 + r, y2), (x2 - r, y2)), ((x1, y1 + r), (x1, y2 - r)),
                 ((x2, y1 + r), (x2, y2 - r))):
        cv2.line(c, a, b, 0, 2)
    for (cx, cy), start in (((x1 + r, y1 + r), 180), ((x2 - r, y1 + r), 270), ((x2 - r, y2 - r), 0),
                            ((x1 + r, y2 - r), 90)):
        cv2.ellipse(c, (cx, cy), (r, r), 0, start, start + 90, 0, 2)
    paste(c, np.asarray(cv2.resize(draw("wheel"), None, fx=1.3, fy=1.3), np.uint8), 440, 80)
    cv2.putText(c, "4x", (x1 + 14, y2 - 14), cv2.FONT_HERSHEY_SIMPLEX, 0.8, 0, 2, cv2.LINE_AA)
    return c


def test_a_callout_is_found_and_what_it_repeats_is_not_reported() -> None:
    page = _callout_page()
    (box,) = callouts(page < 170, CFG.callouts, 150)
    assert abs(box[0] - 380) <= 3 and abs(box[1] - 40) <= 3 and abs(box[2] - 600) <= 3 and abs(box[3] - 330) <= 3
    found = detector()(image_of(page))
    assert [d.label for d in found] == ["wheel"] and found[0].box is not None and found[0].box[0] < 200


def test_an_upright_rectangle_in_a_part_s_drawing_is_no_callout() -> None:
    c = np.full((300, 400), 255, np.uint8)
    cv2.rectangle(c, (60, 60), (300, 220), 0, 2)  # an upright board...
    cv2.line(c, (300, 60), (340, 30), 0, 2)  # ...drawn with its other faces meeting the outline
    cv2.line(c, (300, 220), (340, 190), 0, 2)
    cv2.line(c, (340, 30), (340, 190), 0, 2)
    cv2.line(c, (60, 60), (100, 30), 0, 2)
    cv2.line(c, (100, 30), (340, 30), 0, 2)
    assert callouts(c < 170, CFG.callouts, 150) == ()
    lone = np.full((300, 400), 255, np.uint8)
    cv2.rectangle(lone, (60, 60), (300, 220), 0, 2)
    cv2.line(lone, (60, 140), (110, 140), 0, 2)  # a plate's own line meets its border from inside
    assert callouts(lone < 170, CFG.callouts, 150) == ()
    # A match as large as the frame is no repeat.
    assert not inside((60, 60, 300, 220), (60, 60, 300, 220), CFG.callouts)


# --- sizes on the page, whatever the dpi ---------------------------------------------------------------


def test_marks_and_callouts_are_judged_in_millimetres_whatever_the_dpi() -> None:
    # The same pages drawn three times finer (450 dpi): the dashes are now 21 pixels long, longer than
    # the 14 pixels a dash had at 150 dpi; in millimetres they are the same dashes.
    grey, _ = _page()
    fine = np.kron(grey, np.ones((3, 3), np.uint8))
    expected = np.kron((marks(grey < 170, CFG.marks, 150)).astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    assert expected.any()
    assert np.array_equal(marks(fine < 170, CFG.marks, 450), expected)
    page = _callout_page()
    (box,) = callouts(page < 170, CFG.callouts, 150)
    (big,) = callouts(np.kron(page, np.ones((3, 3), np.uint8)) < 170, CFG.callouts, 450)
    assert all(abs(b - 3 * a) <= 4 for a, b in zip(box, big, strict=True))


@pytest.mark.slow
def test_the_bundled_manual_read_at_150_and_300_dpi_gives_the_same_clear_detections() -> None:
    # Matching runs at 150 dpi for finer images, and every size is on the page: the parts found clearly
    # (0.1 above their threshold) are the same parts at the same places (boxes scaled) at both dpis.
    # Matches right at a threshold may tip either way (the PDF's pixels are resampled twice).
    root = Path(__file__).resolve().parents[1] / "examples" / "office-chair-manual"
    catalog = read_catalog(root / "catalog.yaml")
    det = create(DetectorInput(catalog, root / "catalog.yaml"))
    found = {}
    for dpi in (150, 300):
        images = [im for im in instruction_images(root / "manual.pdf", dpi) if im.name != "page-001"]
        assert all(im.dpi == dpi for im in images)
        found[dpi] = {im.name: det(im) for im in images}
    assert found[150].keys() == found[300].keys() and len(found[150]) == 6

    def clear(dets: tuple[Detection, ...]) -> list[Detection]:
        return [d for d in dets if d.score >= det.threshold(d.label) + 0.1]

    def near(d: Detection, others: tuple[Detection, ...], k: float) -> bool:
        # Boxes compared at 150 dpi, within 5 pixels (0.85 mm).
        assert d.box is not None
        return any(o.label == d.label and o.box is not None
                   and max(abs(a * k - b) * min(1.0, 1 / k) for a, b in zip(d.box, o.box, strict=True)) <= 5
                   for o in others)

    total = 0
    for name, low in found[150].items():
        high = found[300][name]
        assert all(near(d, high, 2.0) for d in clear(low)), name
        assert all(near(d, low, 0.5) for d in clear(high)), name
        total += len(clear(low))
    assert total >= 10  # 12 today: the test compares something


def test_only_fasteners_drawn_at_the_bodies_resolution_are_weighed_by_scale() -> None:
    """A catalog read from a manual cuts its hardware from the inventory at a guessed resolution (5.5x the
    page's) and its bodies from the steps: those fasteners' scales say nothing against the bodies'."""
    blank = np.full((20, 20), 255, np.uint8)
    one_list = [Template("seat", blank, 150.0), Template("screw", blank, 150.0)]
    read = [Template("part-1", blank, 150.0), Template("a100001", blank, 825.0), Template("a100002", blank, 150.0)]
    assert to_scale(one_list, frozenset({"screw"})) == {"screw"}
    assert to_scale(read, frozenset({"a100001", "a100002"})) == {"a100002"}
    assert to_scale([Template("screw", blank, 825.0)], frozenset({"screw"})) == {"screw"}  # no body to differ from
