"""What keeps the template detector from taking clutter for parts: marks (the step number, dashes) left out
of the matching, and matches explained away by the parts drawn over them.

Each on a tiny drawing or detection list made here; the whole chain is checked on the bundled manual in
``test_run.py``.
"""

from __future__ import annotations

import cv2
import numpy as np

from atsg.detect.chamfer import Template
from atsg.detect.explain import explain_away
from atsg.detect.marks import line_art, marks
from atsg.detect.search import Scene, oriented_at
from atsg.detect.template import TemplateDetector
from tests.test_detect import FAST, detector, draw, image_of, paste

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
    m = marks(ink)
    x0, y0, x1, y1 = where["digit"]
    assert m[y0:y1, x0:x1].sum() == ink[y0:y1, x0:x1].sum()  # the whole digit
    assert m[20:58, 200].any() and m[205:230, 200].any()  # dashes above and below the part
    assert not m[60:200, 119:122].any() and not m[199:202, 130:280].any()  # the outline's edges
    assert not m[80, 140] and not m[150:186, 60:72].any()  # solid, but not a step number
    assert not (line_art(ink) & m).any() and (line_art(ink) | m).sum() == ink.sum()


def test_a_lone_short_stroke_and_a_part_drawn_with_thick_lines_are_kept() -> None:
    c = np.full((400, 400), 255, np.uint8)
    cv2.line(c, (20, 20), (20, 30), 0, 1)  # one short stroke, nothing like it close by
    cv2.circle(c, (60, 60), 45, 0, 6)  # an enlarged drawing in the corner: bold lines, but many strokes wide
    ink = c < 170
    assert not marks(ink).any()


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
    pose = det.pose_of(plate)
    assert pose is not None
    alone = oriented_at(scene, pose, round(plate.box[0]) - pose.pad, round(plate.box[1]) - pose.pad)
    kept = explain_away(scene, candidates, lambda h: det.templates[h.template].label, thresholds, det.pose_of, 0.5)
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
    det = TemplateDetector((Template.prepare("plate", plate, FAST.ink), Template.prepare("bracket", bracket, FAST.ink)),
                           {"plate": 0.7, "bracket": 0.7}, FAST)
    canvas = np.full((260, 320), 255, np.uint8)
    paste(canvas, plate, 80, 80)
    scene = Scene(np.pad(canvas, 8, constant_values=255), FAST)
    assert any(det.templates[h.template].label == "bracket" and h.score >= 0.7 for h in det.hits(scene))
    assert [d.label for d in det(image_of(canvas))] == ["plate"]
