"""The parts list told by its templates: a leading page on which most templates appear as they are."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from atsg.ingest.cutfrom import Cut, read_cuts, shown_as_cut
from atsg.ingest.model import InstructionImage, as_rgb
from atsg.ingest.pagekinds import classify
from atsg.model import Detection

from .test_detect import KINDS, catalog, draw, write_templates

Grey = np.ndarray


def paste(canvas: Grey, part: Grey, x: int, y: int) -> None:
    h, w = part.shape
    canvas[y:y + h, x:x + w] = np.minimum(canvas[y:y + h, x:x + w], part)


def page(name: str, number: int, parts: list[Grey]) -> InstructionImage:
    canvas = np.full((300, 1000), 255, np.uint8)
    for i, p in enumerate(parts):
        paste(canvas, p, 10 + i * 195, 60)
    return InstructionImage.of(name, number, (0, 0, 1000, 300), as_rgb(canvas), None, name, dpi=150.0)


CUTS = tuple(Cut(k, draw(k), 150.0) for k in KINDS)


def turned(part: Grey) -> Grey:
    """The part as a step draws it: turned, a little smaller, half hidden behind another part."""
    h, w = part.shape
    small = cv2.resize(part, (w * 4 // 5, h * 4 // 5), interpolation=cv2.INTER_AREA)
    out = np.ascontiguousarray(np.rot90(small))
    out[: out.shape[0] // 2] = 255
    return np.asarray(out, np.uint8)


def test_the_page_the_templates_were_cut_from_is_the_parts_list_whatever_the_detector_saw() -> None:
    cat = catalog()
    parts_page = page("page-001", 1, [draw(k) for k in KINDS])
    step = page("page-002", 2, [turned(draw(k)) for k in KINDS[:3]])
    # The detector's echoes of each type (three per type shown): too many for "about once each".
    echoes = tuple(Detection(k, 0.9, (0, 0, 9, 9)) for k in KINDS for _ in range(3))
    found = [echoes, (Detection("plate", 0.8, (0, 0, 9, 9)), Detection("wheel", 0.8, (0, 0, 9, 9)))]
    _, _, kinds = classify([parts_page, step], found, cat)
    assert kinds == ["step", "step"]  # by the detections alone
    _, _, kinds = classify([parts_page, step], found, cat, cuts=CUTS)
    assert kinds == ["parts", "step"]
    # a detector that saw nothing on it (a model trained on steps only)
    _, _, kinds = classify([parts_page, step], [(), found[1]], cat, cuts=CUTS)
    assert kinds == ["parts", "step"]
    # a step first: not a parts list, though some of its parts are drawn as they are
    first = page("page-001", 1, [draw(k) for k in KINDS[:2]] + [turned(draw(k)) for k in KINDS[2:]])
    _, _, kinds = classify([first, step], [(), found[1]], cat, cuts=CUTS)
    assert kinds == ["step", "step"]


def test_a_template_is_found_as_it_is_and_not_turned_or_hidden() -> None:
    shown = page("p", 1, [draw("plate"), turned(draw("wheel"))])
    assert shown_as_cut([(shown.pixels, shown.dpi)], CUTS) == frozenset({"plate"})
    # at another dpi the template is brought to the page's scale
    half = np.asarray(cv2.resize(shown.pixels, (500, 150), interpolation=cv2.INTER_AREA), np.uint8)
    assert "plate" in shown_as_cut([(half, 75.0)], CUTS)
    assert shown_as_cut([(shown.pixels, shown.dpi)], CUTS, need=1) == frozenset({"plate"})


def test_the_catalogs_templates_are_read_and_an_unreadable_one_is_left_out(tmp_path: Path) -> None:
    paths = write_templates(tmp_path / "templates")
    paths["tube"].write_bytes(b"not a png")
    cat = catalog()
    cuts = read_cuts(cat, tmp_path)
    assert sorted(c.label for c in cuts) == sorted(k for k in KINDS if k != "tube")
    assert all(c.pixels.ndim == 2 and c.dpi > 0 for c in cuts)
