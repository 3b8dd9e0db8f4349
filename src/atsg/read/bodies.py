"""Body parts proposed from the steps: large drawings that are neither hardware nor marks.

The inventory draws only hardware; panels, legs and tops appear first in the steps. In each step
region the step number, the labels, the callout containers (:func:`.blanking.blanks`: those drawn as
containers, not circles found on a board's corner or frames that are a leg's face), the detail panels
(:func:`panels`: upright frames with three sides drawn, and all they hold) and the dashes of guide
lines (:func:`.blanking.undash`) are blanked. The first step's drawings are
its parts (the largest is the first part itself). A later step's largest drawing
(:func:`.inventory.drawings`) is the assembly, and its new parts are
- where the view is kept from the step before, the ink the previous assembly does not cover once fitted
  onto it (:mod:`.newink`): parts drawn where they go, joined to the assembly (Lack's legs standing on
  the top, its shelf leaning in the frame), cut into pieces (:func:`_pieces`);
- where the view changed, the pieces apart from the assembly;
- where the previous assembly fits nowhere (less than :data:`NEW_ASSEMBLY` of its ink lands on ink) and
  the largest drawing is no copy of an earlier assembly at any size, a new assembly is begun (a chair's
  base, Agam's legs and rungs): as in the first step, all its drawings.

Each piece is cut into the solids it draws (:func:`_solids`: parts drawn touching meet over lines, pins
or leaders thinner than a part). A piece is kept if it is large (longest side at least
:data:`MIN_SIDE_MM` and :data:`SIDE_SHARE` of the assembly's), no line (:data:`MIN_THICK_MM` across),
not drawn filled (at most :data:`FILLED` of its hull on ink: arrows are), drawn mostly in straight lines
(at least :data:`STRAIGHT` of its ink on straight segments: boards, legs and rails are; hands and arrows
are not; the first step's largest drawing is its first part, round or not: a stool's seat), drawn whole
with closed outlines where it is a drawing of its own (apart, or in a first or new assembly: at least
:data:`ENCLOSED` of its hull enclosed, which a curved turn arrow is not; what a step adds to an assembly
is a part's visible rest and need not close), no piece of a callout (touching a zoom circle's or frame's
box), not cut by the step's region (its box within :data:`EDGE_PX` of the region's border: Agam's step 9
drew a leg's end cut so) and, lying apart from the assembly, no copy of an earlier assembly at any size
(a turn-over pictogram: Hu's moment invariants of the hulls within :data:`ASSEMBLY_HU`). Pieces alike in
shape are copies of one part (:func:`alike`: sides of their hulls' smallest boxes within
:data:`SIZE_RATIO`, hulls turned along those boxes overlapping by :data:`ALIKE`, either flipped: a copy
turned, lying or mirrored): the first step that draws a shape proposes it, with as many copies as that
step draws; where that step proposes one part only and prints a callout with a count but no article (no
hardware: "4x" by a leg's joint), the larger of the two is its count; a step done more than once ("2x"
by its number) multiplies it. Everything here is a guess for a person to review.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from .blanking import undash
from .glyphs import INK, Grey
from .inventory import drawings
from .model import Callout, Step
from .newink import Ink, added, fit
from .words import Box, Word

MIN_SIDE_MM = 15.0
MIN_THICK_MM = 4.0
SIDE_SHARE = 0.1  # of the assembly's longest side (a caster by a chair base)
SIZE_RATIO = 1.35
ALIKE = 0.75
ASSEMBLY_HU = 0.05  # a copy of an earlier assembly at any size (a turn-over pictogram)
STRAIGHT = 0.55
FRAME_SHARE = 0.7
PIECE_MM = 1.5  # as the inventory joins a drawing's strokes
HIDDEN_MM = 5.0
SOLID_MM, REACH_MM = 1.5, 5.0
ENCLOSED = 0.05  # of its hull at least, enclosed by a drawing apart's outlines: no arrow
FILLED = 0.3  # of its hull on ink: a part drawn filled is an arrow or a pictogram
EDGE_PX = 1  # a drawing this near its step region's border is cut by it
NEW_ASSEMBLY = 0.2  # the previous assembly fits no better: not in this step
_SILHOUETTE = 32


@dataclass(frozen=True, slots=True, eq=False)
class Body:
    """A proposed body part: the step that first draws it, its copies there (boxes in page pixels),
    the crop of its first copy (grey), and its count (the copies, or a callout's count; see the module)."""

    first_step: int
    page: int
    boxes: tuple[Box, ...]
    crop: npt.NDArray[np.uint8]
    count: int = 0

    def __post_init__(self) -> None:
        if self.count == 0:
            object.__setattr__(self, "count", len(self.boxes))


@dataclass(frozen=True, slots=True, eq=False)
class Shape:
    """A drawing's box, its silhouette scaled to one box, its outline and its sides (short, long)."""

    box: Box
    silhouette: npt.NDArray[np.bool_]
    outline: npt.NDArray[np.int32]
    sides: tuple[float, float]


def _segments(ink: Ink, longest: int) -> list[tuple[int, int, int, int]]:
    found = cv2.HoughLinesP(np.ascontiguousarray(ink * 255, np.uint8), 1, np.pi / 180,
                            threshold=max(10, int(0.1 * longest)), minLineLength=max(8, int(0.15 * longest)),
                            maxLineGap=3)
    return [] if found is None else [(int(a), int(b), int(c), int(d)) for a, b, c, d in found.reshape(-1, 4)]


def straight_share(ink: Ink) -> float:
    """Return the share of the ink lying on straight segments of at least 15% of its longest side."""
    total = int(ink.sum())
    if not total:
        return 0.0
    lines = np.zeros_like(ink)
    for x1, y1, x2, y2 in _segments(ink, max(ink.shape)):
        cv2.line(lines, (x1, y1), (x2, y2), 1, 5)
    return float((ink & lines).sum() / total)


def panels(ink: Ink, least: float) -> list[Box]:
    """Return the boxes of the detail panels drawn in the ink: upright rectangles of sides at least
    ``least`` pixels with three of their four sides drawn along :data:`FRAME_SHARE` of their length or
    more (a hand or a screwdriver reaching into a panel breaks its frame on that side)."""
    k = max(3, int(least))
    across = np.asarray(cv2.morphologyEx(ink, cv2.MORPH_OPEN, np.ones((1, k), np.uint8)), np.uint8)
    down = np.asarray(cv2.morphologyEx(ink, cv2.MORPH_OPEN, np.ones((k, 1), np.uint8)), np.uint8)
    lines = np.asarray(cv2.dilate(across | down, np.ones((5, 5), np.uint8)), np.uint8)
    n, _, stats, _ = cv2.connectedComponentsWithStats(lines, connectivity=8)
    out = []
    for x, y, w, h, _area in stats[1:n]:
        if w < least or h < least:
            continue
        x2, y2 = x + w, y + h
        sides = (across[y:y + 6, x:x2].any(axis=0).mean(), across[y2 - 6:y2, x:x2].any(axis=0).mean(),
                 down[y:y2, x:x + 6].any(axis=1).mean(), down[y:y2, x2 - 6:x2].any(axis=1).mean())
        if sum(float(v) >= FRAME_SHARE for v in sides) >= 3:
            out.append((float(x), float(y), float(x2), float(y2)))
    return out


def shape(cut: Ink, box: Box) -> Shape:
    """Return the :class:`Shape` of a drawing's ink ``cut`` to its ``box``: its outline is the
    convex hull of its ink (a drawing's lines need not close), its sides the hull's smallest box's, its
    silhouette the hull filled, turned so that box lies along the axes and scaled to one square."""
    grown = np.asarray(cv2.dilate(np.asarray(cut * 255, np.uint8), np.ones((5, 5), np.uint8)), np.uint8)
    points = cv2.findNonZero(grown)
    if points is None:
        return Shape(box, np.zeros((_SILHOUETTE, _SILHOUETTE), np.bool_), np.zeros((1, 1, 2), np.int32), (1.0, 1.0))
    hull = cv2.convexHull(points)
    (cx, cy), (w, h), angle = cv2.minAreaRect(hull)
    if w < h:  # the long side along x
        angle, w, h = angle + 90.0, h, w
    filled = np.zeros(grown.shape, np.uint8)
    cv2.fillConvexPoly(filled, hull, 255)
    turn = cv2.getRotationMatrix2D((cx, cy), angle, 1.0)
    turn[:, 2] += np.array([w / 2 - cx, h / 2 - cy])
    upright = cv2.warpAffine(filled, turn, (max(1, int(np.ceil(w))), max(1, int(np.ceil(h)))))
    sil = np.asarray(cv2.resize(upright, (_SILHOUETTE, _SILHOUETTE), interpolation=cv2.INTER_AREA) > 127)
    return Shape(box, sil, np.asarray(hull, np.int32), (max(1.0, float(h)), max(1.0, float(w))))


def _near(a: float, b: float) -> bool:
    return max(a, b) <= SIZE_RATIO * max(1.0, min(a, b))


def _overlap(a: npt.NDArray[np.bool_], b: npt.NDArray[np.bool_]) -> float:
    """Return the best overlap (intersection over union) of two upright silhouettes, either flipped."""
    best = 0.0
    for flipped in (b, b[::-1], b[:, ::-1], b[::-1, ::-1]):
        union = np.logical_or(a, flipped).sum()
        best = max(best, float(np.logical_and(a, flipped).sum() / union) if union else 0.0)
    return best


def alike(a: Shape, b: Shape, any_size: bool = False) -> bool:
    """Return whether two drawings are copies of one part, turned or flipped (see the module); with
    ``any_size``, drawn at any size (a copy drawn smaller: the outlines' moments alone)."""
    if any_size:
        return bool(cv2.matchShapes(a.outline, b.outline, cv2.CONTOURS_MATCH_I1, 0.0) <= ASSEMBLY_HU)
    if not (_near(a.sides[0], b.sides[0]) and _near(a.sides[1], b.sides[1])):
        return False
    return _overlap(a.silhouette, b.silhouette) >= ALIKE


Piece = tuple[Box, Ink]  # a drawing's box and its own ink cut to that box


def _pieces(ink: Ink, covered: Ink | None, dpi: float) -> list[Piece]:
    """Return the ink's pieces, each with its own ink only: ink within :data:`PIECE_MM` is one piece,
    and so is ink within :data:`HIDDEN_MM` across ``covered`` (the assembly's own lines, where a new
    part's edge breaks as it passes behind or over a leg)."""
    def disc(mm: float) -> npt.NDArray[np.uint8]:
        r = max(1, round(mm * dpi / 25.4))
        return np.asarray(cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1)), np.uint8)

    joined = np.asarray(cv2.dilate(ink, disc(PIECE_MM)), np.uint8)
    if covered is not None:
        joined |= np.asarray(cv2.dilate(ink, disc(HIDDEN_MM)), np.uint8) & covered
    n, labels, stats, _ = cv2.connectedComponentsWithStats(joined, connectivity=8)
    out = []
    for k in range(1, n):
        x, y, w, h, _area = (int(v) for v in stats[k])
        own = (labels[y:y + h, x:x + w] == k) & (ink[y:y + h, x:x + w] > 0)
        ys, xs = np.nonzero(own)
        if len(xs):
            cut = np.asarray(own[ys.min():ys.max() + 1, xs.min():xs.max() + 1], np.uint8)
            out.append(((float(x + xs.min()), float(y + ys.min()), float(x + xs.max()), float(y + ys.max())), cut))
    return out


def _filled(cut: Ink) -> Ink:
    """Return the ink with the areas its closed outlines enclose filled (lines a pixel apart closed)."""
    closed = np.asarray(cv2.dilate(cut, np.ones((3, 3), np.uint8)), np.uint8)
    h, w = closed.shape
    outside = np.pad(1 - closed, 1, constant_values=1).astype(np.uint8)
    cv2.floodFill(outside, np.zeros((h + 4, w + 4), np.uint8), (0, 0), 2)
    return np.asarray(outside[1:-1, 1:-1] != 2, np.uint8)


def enclosed(cut: Ink, hull_area: float) -> float:
    """Return the share of a drawing's hull (of area ``hull_area``) that its closed outlines enclose
    without ink: a part drawn whole closes its outline round its faces; an arrow, a leader or a
    bracket of lines encloses nothing."""
    filled = _filled(cut)
    grown = np.asarray(cv2.dilate(cut, np.ones((3, 3), np.uint8)), np.uint8)
    return float(filled.sum() - grown.sum()) / max(1.0, hull_area)


def _solids(piece: Piece, dpi: float) -> list[Piece]:
    """Return a piece cut into the solids it draws: parts drawn touching (a stool's legs on its seat, a
    backrest in a seat) meet over lines, dowels or leaders thinner than a part (:data:`MIN_THICK_MM`).
    The piece's closed outlines are filled and eroded by :data:`SOLID_MM`; each core left large enough
    is a solid, and takes the ink nearest to it within :data:`REACH_MM` (thin ink farther off is a
    dowel or a leader: left out). A piece with fewer than two cores is returned whole."""
    box, cut = piece
    r = max(1, round(SOLID_MM * dpi / 25.4))
    filled = _filled(cut)
    disc = np.asarray(cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1)), np.uint8)
    core = np.asarray(cv2.erode(filled, disc), np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(core, connectivity=8)
    big = [k for k in range(1, n) if stats[k, cv2.CC_STAT_AREA] >= (2 * r) ** 2]
    if len(big) < 2:
        return [piece]
    seeds = np.where(np.isin(labels, big), 0, 1).astype(np.uint8)
    dist, nearest = cv2.distanceTransformWithLabels(seeds, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL)
    zeros = labels.ravel()[np.flatnonzero(seeds.ravel() == 0)]
    owner = zeros[np.asarray(nearest, np.int64) - 1]
    near = (dist <= REACH_MM * dpi / 25.4) & (cut > 0)
    out = []
    for k in big:
        own = near & (owner == k)
        ys, xs = np.nonzero(own)
        if len(xs):
            sub = np.asarray(own[ys.min():ys.max() + 1, xs.min():xs.max() + 1], np.uint8)
            out.append(((box[0] + xs.min(), box[1] + ys.min(), box[0] + xs.max(), box[1] + ys.max()), sub))
    return out


def _area(b: Box) -> float:
    return (b[2] - b[0]) * (b[3] - b[1])


def _cut_by_region(box: Box, shape: tuple[int, ...]) -> bool:
    """Return whether a drawing's box reaches the border of the step's region (``shape``: its pixels)."""
    h, w = shape[:2]
    return box[0] <= EDGE_PX or box[1] <= EDGE_PX or box[2] >= w - 1 - EDGE_PX or box[3] >= h - 1 - EDGE_PX


def _touches(box: Box, others: Sequence[Box], slack: float) -> bool:
    return any(box[0] <= o[2] + slack and o[0] <= box[2] + slack and box[1] <= o[3] + slack
               and o[1] <= box[3] + slack for o in others)


def propose_bodies(steps: Sequence[Step], greys: Sequence[Grey], words: Sequence[Sequence[Word]],
                   blanked: Sequence[Sequence[Box]], dpi: float, callouts: Sequence[Callout] = ()) -> list[Body]:
    """Return the body parts the steps draw (``words``/``blanked``: per page, the labels and the
    container boxes to leave out; ``callouts``: the steps' callouts, for the counts)."""
    known: list[Shape] = []
    assemblies: list[Shape] = []
    out: list[Body] = []
    least = MIN_SIDE_MM * dpi / 25.4
    previous: Ink | None = None
    for s in steps:
        x1, y1, x2, y2 = s.region
        page = greys[s.page - 1].copy()
        for box in (s.mark, *(w.box for w in words[s.page - 1]), *blanked[s.page - 1]):
            page[max(0, int(box[1])):int(box[3]) + 1, max(0, int(box[0])):int(box[2]) + 1] = 255
        local = page[y1:y2, x1:x2]
        for px1, py1, px2, py2 in panels(np.asarray(local < INK, np.uint8), least):
            local[int(py1):int(py2) + 1, int(px1):int(px2) + 1] = 255  # a detail panel is no part drawn
        undash(local, dpi)
        ink = np.asarray(local < INK, np.uint8)
        found = drawings(local, dpi, [])
        if not found:
            continue
        largest = max(found, key=_area)
        boxes = [(b[0] - x1, b[1] - y1, b[2] - x1, b[3] - y1) for b in blanked[s.page - 1]]
        fitted = fit(previous, ink) if previous is not None else None
        new = added(previous, ink, dpi, fitted) if previous is not None else None
        apart = [largest]  # boxes a candidate must not lie in to be tested for a copy of the assembly
        begun = previous is None or (fitted is not None and fitted[0] < NEW_ASSEMBLY and not any(
            alike(shape(ink[int(largest[1]):int(largest[3]) + 1, int(largest[0]):int(largest[2]) + 1], largest),
                  a, any_size=True) for a in assemblies))
        whole = new is None  # drawings apart or a new assembly: drawn whole, not what a step adds to one
        if new is not None:
            candidates, apart = _pieces(new.ink, new.covered, dpi), [new.box]
        elif begun:  # the first step, or a new assembly begun: all its drawings are parts
            candidates = _pieces(ink, None, dpi)
        else:  # the drawings apart from the assembly
            candidates = [p for p in _pieces(ink, None, dpi) if not _touches(p[0], [largest], 0.0)]
        candidates = [p for c in candidates for p in _solids(c, dpi)]
        side = max(largest[2] - largest[0], largest[3] - largest[1])
        # The first step's largest drawing is its first part, even joined to a callout by its leader.
        first = max((b for b, _ in candidates), key=_area) if begun and candidates else None
        shapes: list[Shape] = []
        cuts: dict[int, Ink] = {}
        for b, cut in candidates:
            longest = max(b[2] - b[0], b[3] - b[1])
            if longest < least or longest < SIDE_SHARE * side:
                continue
            if _cut_by_region(b, local.shape):
                continue  # cut by the step's region: a piece of a drawing that goes on past it
            if b != first and _touches(b, boxes, 2.0):
                continue  # a piece of a callout's drawing, cut by its circle or frame
            if b != first and straight_share(cut) < STRAIGHT:
                continue
            sh = shape(cut, b)
            if sh.sides[0] < MIN_THICK_MM * dpi / 25.4:
                continue  # a line: no part is drawn so thin
            if cut.sum() > FILLED * cv2.contourArea(sh.outline):
                continue  # drawn filled: an arrow, not a part's outline
            if whole and b != first and enclosed(cut, cv2.contourArea(sh.outline)) < ENCLOSED:
                continue  # a drawing apart that closes no outline: an arrow or a bracket
            inside = _touches(b, apart, 0.0)  # new ink in the assembly is no copy of it
            if inside or not any(alike(sh, a, any_size=True) for a in assemblies):
                shapes.append(sh)
                cuts[id(sh)] = cut
        groups: list[list[Shape]] = []
        for sh in shapes:
            if any(alike(sh, k) for k in known):
                continue
            group = next((g for g in groups if alike(sh, g[0])), None)
            if group is None:
                groups.append([sh])
            else:
                group.append(sh)
        printed = [c.count for c in callouts if c.step == s.number and c.article is None]
        for g in groups:
            fx1, fy1, fx2, fy2 = (int(v) for v in g[0].box)
            crop = np.where(cuts[id(g[0])] > 0, local[fy1:fy2 + 1, fx1:fx2 + 1], 255)
            count = (max([len(g), *printed]) if len(groups) == 1 else len(g)) * s.repeat
            out.append(Body(s.number, s.page, tuple((b.box[0] + x1, b.box[1] + y1, b.box[2] + x1, b.box[3] + y1)
                                                    for b in g), np.asarray(crop, np.uint8), count))
            known.extend(g)
        lx1, ly1, lx2, ly2 = (int(v) for v in largest)
        previous = ink[ly1:ly2 + 1, lx1:lx2 + 1].copy()
        assemblies.append(shape(previous, largest))
    return out
