"""The inventory: each hardware item drawn once, with its count ("4x") and its 6-digit article.

On an inventory page, every count label names one item: the drawing nearest to it, preferring one
above it (manuals print the count under the item, or beside it). Drawings are the page's ink with the
labels taken out, each blob grown by :data:`JOIN_MM` so that a screw's head and shank stay one. An
article number belongs to the drawing nearest to it of *all* drawings: one printed in an info frame or
beside a pictogram stays with that, not with the nearest item; articles inside a frame (an info box
showing how the allen key fits its handle) name nothing. An article whose drawing has no count label
read is an item of unknown count (``count`` None), for the catalog to guess and mark. An item supplied
once (an allen key, a marking jig) is taken for a tool rather than a fastener.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from .containers import FRAME, Container
from .glyphs import INK, Grey
from .model import Item
from .words import ARTICLE, COUNT, Box, Word

JOIN_MM = 1.5
MIN_DRAWING_MM = 3.0
BELOW_PENALTY = 2.0  # a drawing below its count label is this much farther than it looks
MAX_GAP_MM = 25.0  # a label farther than this from every drawing names none


def drawings(grey: Grey, dpi: float, labels: Sequence[Box]) -> list[Box]:
    """Return the boxes of the page's drawings, the label boxes blanked first."""
    ink = (grey < INK).astype(np.uint8)
    for x1, y1, x2, y2 in labels:
        ink[max(0, int(y1) - 1):int(y2) + 2, max(0, int(x1) - 1):int(x2) + 2] = 0
    grow = max(1, round(JOIN_MM * dpi / 25.4))
    joined = cv2.dilate(ink, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * grow + 1, 2 * grow + 1)))
    n, _, stats, _ = cv2.connectedComponentsWithStats(joined, connectivity=8)
    least = MIN_DRAWING_MM * dpi / 25.4
    out = []
    for x, y, w, h, _area in stats[1:n]:
        if max(w, h) - 2 * grow >= least:  # the drawing's own size, not its grown one (a stray digit is none)
            out.append((float(x + grow), float(y + grow), float(x + w - grow), float(y + h - grow)))
    return out


def gap(a: Box, b: Box) -> float:
    """Return the distance between two boxes (0 when they touch or overlap)."""
    dx = max(a[0] - b[2], 0.0, b[0] - a[2])
    dy = max(a[1] - b[3], 0.0, b[1] - a[3])
    return float(np.hypot(dx, dy))


def _count_gap(label: Box, drawing: Box) -> float:
    d = gap(label, drawing)
    above = drawing[3] <= label[1] + 0.5 * (label[3] - label[1])
    return d if above else d * BELOW_PENALTY + 1.0


def items(page: int, grey: Grey, dpi: float, words: Sequence[Word],
          containers: Sequence[Container] = ()) -> list[Item]:
    """Return the inventory items of one page (see the module), in reading order."""
    counts = [w for w in words if w.kind == COUNT]
    articles = [w for w in words if w.kind == ARTICLE]
    frames = [c for c in containers if c.kind == FRAME]
    articles = [a for a in articles if not any(f.holds(a.centre) for f in frames)]
    boxes = drawings(grey, dpi, [w.box for w in counts + articles])
    far = MAX_GAP_MM * dpi / 25.4
    near = 3.0 * dpi / 25.4
    boxes = [b for b in boxes if not any(max(abs(b[k] - f.box[k]) for k in range(4)) <= near for f in frames)]
    pairs = sorted((_count_gap(c.box, b), ci, bi) for ci, c in enumerate(counts) for bi, b in enumerate(boxes))
    owner: dict[int, int] = {}  # drawing -> count label
    taken: set[int] = set()
    for d, ci, bi in pairs:
        if d > far or ci in taken or bi in owner:
            continue
        owner[bi] = ci
        taken.add(ci)
    named: dict[int, list[tuple[float, Word]]] = {}
    for a in articles:
        if not boxes:
            break
        bi = min(range(len(boxes)), key=lambda i: gap(a.box, boxes[i]))
        if gap(a.box, boxes[bi]) <= far:
            named.setdefault(bi, []).append((gap(a.box, boxes[bi]), a))
    out = []
    for bi, ci in owner.items():
        count = counts[ci]
        arts = sorted(named.get(bi, []), key=lambda t: t[0])
        article = arts[0][1].value if arts else None
        labels = (count.box, *(a.box for _, a in arts))
        n = count.number
        out.append(Item(page, boxes[bi], n, article, labels, tool=n == 1))
    for bi, arts in named.items():
        if bi not in owner:
            first = min(arts, key=lambda t: t[0])[1]
            out.append(Item(page, boxes[bi], None, first.value, tuple(a.box for _, a in arts)))
    return sorted(out, key=lambda it: (round(it.box[1] / (20 * dpi / 25.4)), it.box[0]))
