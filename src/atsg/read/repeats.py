"""A step's repeat mark: the "2x" printed beside a step (do it twice), not in any callout.

A count label is a step's repeat mark when it labels no callout: it lies farther than
:data:`~.callouts.NEAR_MM` from every zoom circle and frame of the page, and no article is printed within
:data:`~.callouts.LOOSE_MM` of it (a callout counts the hardware its article names, even where its circle
was not found: broken by the part drawn across it). And it stands by the step number: below it in its
column (its centre within :data:`COLUMN` number heights of the number's left and right edges), or
beside it on its row (within :data:`BESIDE` number heights right of it). And it stands in white
space: no ink but its own within :data:`CLEAR` of its heights around it (a count printed on a panel's
frame, whose outline it broke so that the frame was not found, labels that panel). Of several such
marks, the nearest to the number is the step's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

from .callouts import LOOSE_MM, NEAR_MM
from .containers import Container
from .glyphs import INK, Grey
from .model import PageText, Step
from .words import ARTICLE, COUNT, Word

COLUMN = 1.0  # number heights either side of the step number that a repeat mark's centre lies within
BESIDE = 4.0  # number heights right of the step number that a mark on its row lies within
OWN = 0.15  # of the mark's height: grown by this much, its box holds all its own ink
CLEAR = 1.0  # of the mark's height: the white margin around it (labels knock a gap out of the lines they sit on)


def _clear(grey: Grey, box: tuple[float, float, float, float]) -> bool:
    """Return whether the margin around ``box`` holds no ink (the box grown a little first: a text
    layer's box may sit a pixel or two off the ink)."""
    h, w = grey.shape
    own = max(2, round(OWN * (box[3] - box[1])))
    m = max(own + 2, round(CLEAR * (box[3] - box[1])))
    x1, y1, x2, y2 = (round(v) for v in box)
    ox, oy = max(0, x1 - m), max(0, y1 - m)
    ring = (grey[oy:min(h, y2 + m), ox:min(w, x2 + m)] < INK).copy()
    ring[max(0, y1 - own - oy):y2 + own - oy, max(0, x1 - own - ox):x2 + own - ox] = False
    return not bool(ring.any())


def repeat_mark(step: Step, words: Sequence[Word], containers: Sequence[Container], grey: Grey,
                dpi: float) -> Word | None:
    """Return the repeat mark of ``step`` among its page's ``words`` (``grey``: the page), or None when it
    is done once."""
    x1, y1, x2, y2 = step.mark
    h = y2 - y1
    near = NEAR_MM * dpi / 25.4
    rx1, ry1, rx2, ry2 = step.region
    loose = LOOSE_MM * dpi / 25.4
    articles = [a.centre for a in words if a.kind == ARTICLE]
    marks = []
    for w in words:
        cx, cy = w.centre
        if w.kind != COUNT or w.number < 2 or not (rx1 <= cx < rx2 and ry1 <= cy < ry2):
            continue
        below = cy > y2 and x1 - COLUMN * h <= cx <= x2 + COLUMN * h
        beside = y1 <= cy <= y2 and x2 < cx <= x2 + BESIDE * h
        if not (below or beside) or any(k.gap(w.box) <= near for k in containers):
            continue
        if any(math.hypot(ax - cx, ay - cy) <= loose for ax, ay in articles) or not _clear(grey, w.box):
            continue
        marks.append(w)
    return min(marks, key=lambda w: math.hypot(w.centre[0] - x2, w.centre[1] - y2), default=None)


def with_repeats(steps: Sequence[Step], pages: Sequence[PageText], greys: Sequence[Grey], dpi: float) -> list[Step]:
    """Return ``steps`` with each one's ``repeat`` and ``repeat_mark`` read from its page."""
    out = []
    for s in steps:
        p = pages[s.page - 1]
        mark = repeat_mark(s, p.words, p.containers, greys[s.page - 1], dpi)
        out.append(s if mark is None else replace(s, repeat=mark.number, repeat_mark=mark.box))
    return out
