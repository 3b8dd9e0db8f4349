"""What is blanked in a step before looking for its parts: the callout containers drawn as such, and the
dashes of guide lines.

The container finders (:mod:`.containers`) serve the callout reader, which wants every candidate; the
body proposals want only what is drawn as a container, since a box blanked where none is drawn cuts the
parts drawn there (:func:`blanks`). Guide lines lead a screw or a part to where it goes, and join a part
drawn apart to its assembly (:func:`undash`).
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from .containers import CIRCLE, Container, rim
from .glyphs import INK, Grey
from .model import Callout
from .words import Box

DASH_MM = 2.0
DRAWN_RIM, WHITE_BESIDE = 0.7, 0.2  # a zoom circle's rim: drawn, white beside (no callout names it)
FRAME_MARGIN_MM = 1.0
FACE_MM = 2.0  # a frame's outline going on past it this far on two sides: a part's face
FRAME_ASPECT, HOLDS = 6.0, 0.005  # a frame, not a leg's face: its sides' ratio at most, its inside on ink


def undash(local: Grey, dpi: float) -> None:
    """Blank the specks of ink no longer than :data:`DASH_MM` in ``local`` (in place): the dashes of
    the guide lines that lead a screw or a part into its hole, which would join a part drawn apart to
    the assembly it goes onto (a bookshelf's top held above the frame by its screws' lines)."""
    _n, labels, stats, _ = cv2.connectedComponentsWithStats(np.asarray(local < INK, np.uint8), connectivity=8)
    least = DASH_MM * dpi / 25.4
    specks = np.nonzero(np.maximum(stats[:, cv2.CC_STAT_WIDTH], stats[:, cv2.CC_STAT_HEIGHT]) <= least)[0]
    specks = specks[specks > 0]
    if len(specks):
        local[np.isin(labels, specks)] = 255


def _a_face(grey: Grey, box: Box, dpi: float) -> bool:
    """Return whether a frame's outline is a face of a drawn part: the ink it is drawn with goes on
    past the frame by :data:`FACE_MM` on two sides or more (a board's or a rail's other faces, drawn
    joined to its end face), where a detail frame stands alone or sends one leader out."""
    reach = round(FACE_MM * dpi / 25.4)
    x1, y1, x2, y2 = (int(v) for v in box)
    h, w = grey.shape
    ox, oy = max(0, x1 - 2 * reach), max(0, y1 - 2 * reach)
    crop = np.asarray(grey[oy:min(h, y2 + 2 * reach + 1), ox:min(w, x2 + 2 * reach + 1)] < INK, np.uint8)
    _n, labels = cv2.connectedComponents(crop, connectivity=8)
    bx1, by1, bx2, by2 = x1 - ox, y1 - oy, x2 - ox, y2 - oy
    band = np.zeros(crop.shape, np.bool_)  # the outline: the box's border, two pixels either side
    band[max(0, by1 - 2):by2 + 3, max(0, bx1 - 2):bx2 + 3] = True
    band[by1 + 3:by2 - 2, bx1 + 3:bx2 - 2] = False
    owners = np.unique(labels[band & (crop > 0)])
    ys, xs = np.nonzero(np.isin(labels, owners[owners > 0]))
    if not len(xs):
        return False
    past = (xs.min() < bx1 - reach, ys.min() < by1 - reach, xs.max() > bx2 + reach, ys.max() > by2 + reach)
    return sum(bool(p) for p in past) >= 2


def blanks(containers: Sequence[Container], callouts: Sequence[Callout], grey: Grey, dpi: float) -> list[Box]:
    """Return the boxes of a page's containers to blank before looking for parts: those a callout is
    read in, and the others drawn as containers. The container finders also find circles on the corners
    of boards and on the ellipses of round parts, and frames that are a square leg's face drawn
    upright; blanking those would cut the parts drawn there and drop the pieces left touching them (a
    bookshelf's side panels, a stool's seat, a trestle's legs). So a circle is kept if it is drawn as a
    zoom circle (:func:`.containers.rim`: at least :data:`DRAWN_RIM` of the rim on ink, at most
    :data:`WHITE_BESIDE` of the rings beside it); a frame if it is no longer than :data:`FRAME_ASPECT`
    times its width, holds something (:data:`HOLDS` of its inside on ink) and is no part's face
    (:func:`_a_face`: a trestle's rail seen from its end), grown by :data:`FRAME_MARGIN_MM` (its box
    may be its outline's inner edge)."""
    held = {c.container for c in callouts if c.container is not None}
    grow = FRAME_MARGIN_MM * dpi / 25.4

    def drawn(k: Container) -> bool:
        if k.kind == CIRCLE:
            on, beside = rim(grey, k, dpi)
            return on >= DRAWN_RIM and beside <= WHITE_BESIDE
        x1, y1, x2, y2 = (int(v) for v in k.box)
        w, h = x2 - x1, y2 - y1
        m = round(grow)
        inside = grey[y1 + m:y2 - m, x1 + m:x2 - m]
        return (max(w, h) <= FRAME_ASPECT * max(1, min(w, h)) and inside.size > 0
                and (inside < INK).mean() >= HOLDS and not _a_face(grey, k.box, dpi))

    return [k.box if k.kind == CIRCLE else (k.box[0] - grow, k.box[1] - grow, k.box[2] + grow, k.box[3] + grow)
            for k in containers if k in held or drawn(k)]
