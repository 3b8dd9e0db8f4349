"""Body parts proposed from the steps: large drawings that are neither hardware nor marks.

The inventory draws only hardware; panels, legs and tops appear first in the steps. In each step
region, with the step number, the labels, the callout containers and what they hold blanked, the ink is
joined into drawings (:func:`.inventory.drawings`). A step's largest drawing is the assembly being built
(in the first step, the first body part itself); the other drawings at least :data:`MIN_SHARE` of it
are parts brought to it, if they are drawn with straight edges (at least :data:`EDGES` straight lines of
:data:`EDGE_SHARE` of their longest side: boards, legs and rails are; hands, arrows and turn-over
pictograms mostly are not). Drawings alike in shape (size within :data:`SIZE_RATIO`, silhouettes
overlapping by :data:`ALIKE` once scaled to one box) are copies of one part: the first step that draws
a shape proposes it, with as many copies as that step draws. Everything here is a guess for a person to
review: a part drawn joined to the assembly, or in another view, is missed or proposed twice.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from .glyphs import INK, Grey
from .inventory import drawings
from .model import Step
from .words import Box, Word

MIN_SHARE = 0.15  # of the step's largest drawing's area
MIN_SIDE_MM = 15.0
SIZE_RATIO = 1.35
ALIKE = 0.6
_SILHOUETTE = 32
EDGES = 2
EDGE_SHARE = 0.3


def straight_edges(grey: Grey, box: Box) -> int:
    """Return how many straight lines at least :data:`EDGE_SHARE` of the box's longest side it holds."""
    x1, y1, x2, y2 = (int(v) for v in box)
    cut = (grey[y1:y2 + 1, x1:x2 + 1] < INK).astype(np.uint8) * 255
    longest = max(x2 - x1, y2 - y1)
    found = cv2.HoughLinesP(cut, 1, np.pi / 180, threshold=max(10, int(0.2 * longest)),
                            minLineLength=int(EDGE_SHARE * longest), maxLineGap=3)
    return 0 if found is None else len(found)


@dataclass(frozen=True, slots=True, eq=False)
class Body:
    """A proposed body part: the step that first draws it, its copies there (boxes in page pixels),
    and the crop of its first copy (grey)."""

    first_step: int
    page: int
    boxes: tuple[Box, ...]
    crop: npt.NDArray[np.uint8]


def _silhouette(grey: Grey, box: Box) -> npt.NDArray[np.bool_]:
    x1, y1, x2, y2 = (int(v) for v in box)
    cut = np.asarray((grey[y1:y2 + 1, x1:x2 + 1] < INK).astype(np.uint8) * 255, np.uint8)
    cut = np.asarray(cv2.dilate(cut, np.ones((5, 5), np.uint8)), np.uint8)
    return np.asarray(cv2.resize(cut, (_SILHOUETTE, _SILHOUETTE), interpolation=cv2.INTER_AREA) > 64)


def _alike(a: tuple[Box, npt.NDArray[np.bool_]], b: tuple[Box, npt.NDArray[np.bool_]]) -> bool:
    (ba, sa), (bb, sb) = a, b
    wa, ha, wb, hb = ba[2] - ba[0], ba[3] - ba[1], bb[2] - bb[0], bb[3] - bb[1]
    for x, y in ((wa, wb), (ha, hb)):
        if max(x, y) > SIZE_RATIO * max(1.0, min(x, y)):
            return False
    union = np.logical_or(sa, sb).sum()
    return bool(union and np.logical_and(sa, sb).sum() / union >= ALIKE)


def propose_bodies(steps: Sequence[Step], greys: Sequence[Grey], words: Sequence[Sequence[Word]],
                   blanked: Sequence[Sequence[Box]], dpi: float) -> list[Body]:
    """Return the body parts the steps draw (``words``/``blanked``: per page, the labels and the
    container boxes to leave out)."""
    known: list[tuple[Box, npt.NDArray[np.bool_]]] = []
    out: list[Body] = []
    least = MIN_SIDE_MM * dpi / 25.4
    for s in steps:
        grey = greys[s.page - 1]
        x1, y1, x2, y2 = s.region
        page = grey.copy()
        for box in (s.mark, *(w.box for w in words[s.page - 1]), *blanked[s.page - 1]):
            page[max(0, int(box[1])):int(box[3]) + 1, max(0, int(box[0])):int(box[2]) + 1] = 255
        local = page[y1:y2, x1:x2]
        found = [(b[0] + x1, b[1] + y1, b[2] + x1, b[3] + y1) for b in drawings(local, dpi, [])]
        found = [b for b in found if max(b[2] - b[0], b[3] - b[1]) >= least and straight_edges(page, b) >= EDGES]
        if not found:
            continue
        area = [(b[2] - b[0]) * (b[3] - b[1]) for b in found]
        order = sorted(range(len(found)), key=lambda i: -area[i])
        largest = order[0]
        shapes = {i: (found[i], _silhouette(page, found[i])) for i in order if area[i] >= MIN_SHARE * area[largest]}
        # The assembly of a later step is no new part: only the first step's largest drawing is one.
        candidates = [i for i in shapes if i != largest or not out]
        new: list[list[int]] = []
        for i in candidates:
            if any(_alike(shapes[i], k) for k in known):
                continue
            group = next((g for g in new if _alike(shapes[i], shapes[g[0]])), None)
            if group is None:
                new.append([i])
            else:
                group.append(i)
        for group in new:
            first = found[group[0]]
            fx1, fy1, fx2, fy2 = (int(v) for v in first)
            out.append(Body(s.number, s.page, tuple(found[i] for i in group), page[fy1:fy2 + 1, fx1:fx2 + 1].copy()))
            known.extend(shapes[i] for i in group)
    return out
