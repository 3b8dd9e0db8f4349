"""Where short printed strings are on a page: glyph-sized ink components linked into lines.

A label in a manual ("4x", "100001", a step number) is a short run of separate, similar-sized glyphs,
upright or turned to any angle (along a screw's shank). Ink components of glyph size are linked when
their centres lie within about one glyph of each other and their sizes are alike; each linked run of at
most :data:`MAX_GLYPHS` glyphs is a candidate line. Its upright crops (the line turned so that it reads
left to right, both ways round where the angle leaves the direction open) hold only the run's own ink,
so the drawing the label sits on does not reach the recogniser.

Sizes are in physical units (the page's dpi), so the same rules hold at every resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

Grey = npt.NDArray[np.uint8]
Box = tuple[int, int, int, int]

INK = 150  # grey level below which a pixel is ink
MIN_GLYPH_MM = 0.8  # smallest glyph height read (the article numbers printed along a screw)
MAX_GLYPH_MM = 14.0  # largest (a bold step number)
STEP_MM = 4.0  # a lone glyph at least this tall may be a step number; smaller ones are not read
BOLD = 0.2  # stroke weight (thickest stroke over glyph size) of a bold number; plain text is lighter
MAX_GLYPHS = 7  # an article number's six digits, and one glyph to spare
_UPRIGHT = 8.0  # degrees: a line this close to level is read level only
_SHORT_UPRIGHT = 25.0  # the same for runs of up to three glyphs
_LINK = 1.25  # centre distance, in glyph sizes, that links two glyphs
_ALIKE = 1.8  # largest size ratio of two linked glyphs
_RUN = 1.25  # a blob this many times longer than thick may be glyphs touching (linked by its thickness)
_SAME = 1.35  # largest ratio of such a blob's thickness to its neighbour glyph's height
_ALONG = math.cos(math.radians(25.0))  # and its neighbour lies within this angle of its length
_MARGIN = 0.15  # of the glyph size, around a crop (more and a lone bold glyph reads as nothing)


@dataclass(frozen=True, slots=True, eq=False)
class Line:
    """A candidate line: its box on the page, glyph count, glyph size (px), angle (degrees, the reading
    direction), stroke weight (the thickest stroke over the glyph size: bold step numbers are heavy),
    and its upright crops (dark on white) in the orders it may read."""

    box: Box
    glyphs: int
    size: float
    angle: float
    weight: float
    crops: tuple[Grey, ...]


def _glyphs(ink: npt.NDArray[np.uint8], dpi: float) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.int32], list[int]]:
    n, labels, stats, _ = cv2.connectedComponentsWithStats(ink, connectivity=8)
    px = dpi / 25.4
    lo, hi = MIN_GLYPH_MM * px, MAX_GLYPH_MM * px
    keep = []
    for i in range(1, n):
        _, _, w, h, area = (int(v) for v in stats[i])
        size = max(w, h)
        if lo <= size <= hi and area >= 3 and area <= 0.85 * w * h + 4 and min(w, h) >= 1:
            keep.append(i)
    return np.asarray(labels, np.int32), np.asarray(stats, np.int32), keep


def _thickness(labels: npt.NDArray[np.int32], stats: npt.NDArray[np.int32], i: int) -> tuple[float, float, float]:
    """Return the short and long side of component ``i``'s smallest turned rectangle, and the long side's
    direction (radians)."""
    x, y, w, h = (int(v) for v in stats[i, :4])
    ys, xs = np.nonzero(labels[y:y + h, x:x + w] == i)
    (_, _), (a, b), turn = cv2.minAreaRect(np.column_stack([xs, ys]).astype(np.float32))
    return min(a, b) + 1.0, max(a, b) + 1.0, math.radians(turn if a >= b else turn + 90.0)


def _link(labels: npt.NDArray[np.int32], stats: npt.NDArray[np.int32], keep: list[int]) -> list[list[int]]:
    centres = np.array([[stats[i, 0] + stats[i, 2] / 2, stats[i, 1] + stats[i, 3] / 2] for i in keep], np.float32)
    sizes = np.array([max(stats[i, 2], stats[i, 3]) for i in keep], np.float32)
    parent = list(range(len(keep)))

    def root(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    sides: dict[int, tuple[float, float, float]] = {}

    def side(k: int) -> tuple[float, float, float]:
        if k not in sides:
            sides[k] = _thickness(labels, stats, keep[k])
        return sides[k]

    def merged(k: int, other: int) -> bool:
        # Small turned digits touch at the ink threshold: "4606" at 30 degrees is one blob, longer than
        # thick, as thick as its neighbour glyph is tall, and that neighbour lies along its length (a
        # screw's thread crests beside an article printed along the shank lie across it).
        thick, long, turn = side(k)
        glyph = side(other)[1]
        if long < _RUN * thick or glyph > _SAME * thick or thick > _SAME * glyph:
            return False
        dx, dy = (float(v) for v in centres[other] - centres[k])
        return abs(dx * math.cos(turn) + dy * math.sin(turn)) >= _ALONG * math.hypot(dx, dy)

    cell = float(sizes.max()) * _LINK if len(keep) else 1.0
    grid: dict[tuple[int, int], list[int]] = {}
    for k, (x, y) in enumerate(centres):
        grid.setdefault((int(x // cell), int(y // cell)), []).append(k)
    for (gx, gy), members in grid.items():
        near = [m for dx in (-1, 0, 1) for dy in (-1, 0, 1) for m in grid.get((gx + dx, gy + dy), ())]
        for a in members:
            for b in near:
                if b <= a:
                    continue
                big, small = max(sizes[a], sizes[b]), min(sizes[a], sizes[b])
                if big > _ALIKE * small and not (merged(a, b) if sizes[a] >= sizes[b] else merged(b, a)):
                    continue
                if float(np.hypot(*(centres[a] - centres[b]))) <= _LINK * big:
                    parent[root(a)] = root(b)
    groups: dict[int, list[int]] = {}
    for k in range(len(keep)):
        groups.setdefault(root(k), []).append(keep[k])
    return list(groups.values())


def _crop(ink: Grey, centre: tuple[float, float], length: float, height: float, angle: float) -> Grey:
    """Return the upright crop of ``ink`` (the run's own grey pixels on white) around ``centre``, read
    along ``angle``."""
    w, h = max(4, math.ceil(length)), max(4, math.ceil(height))
    m = cv2.getRotationMatrix2D(centre, angle, 1.0)
    m[0, 2] += w / 2 - centre[0]
    m[1, 2] += h / 2 - centre[1]
    return np.asarray(cv2.warpAffine(ink, m, (w, h), flags=cv2.INTER_LINEAR, borderValue=255), np.uint8)


def _axis(mask: Grey, stats: npt.NDArray[np.int32], group: list[int],
          origin: tuple[int, int]) -> tuple[float, tuple[float, float], float, float]:
    """Return a run's reading angle (degrees, clockwise on the page, in (-90, 90]), centre (in ``mask``),
    length along and height across that direction. The direction is the glyph centres' principal axis:
    a run of two or three glyphs has a near-square box whose rectangle says nothing of its direction."""
    centres = np.array([[stats[i, 0] + stats[i, 2] / 2 - origin[0], stats[i, 1] + stats[i, 3] / 2 - origin[1]]
                        for i in group], np.float64)
    spread = centres - centres.mean(axis=0)
    _, _, vt = np.linalg.svd(spread, full_matrices=False)
    dx, dy = float(vt[0, 0]), float(vt[0, 1])
    angle = math.degrees(math.atan2(dy, dx))  # image y points down: positive turns clockwise on the page
    angle = (angle + 90.0) % 180.0 - 90.0
    # A short run's centres wander with its glyphs' heights ("4x": the x is lower): level unless clearly not.
    if abs(angle) < (_UPRIGHT if len(group) > 3 else _SHORT_UPRIGHT):
        angle, dx, dy = 0.0, 1.0, 0.0
    elif angle == -90.0:
        angle = 90.0
    ys, xs = np.nonzero(mask)
    along = xs * dx + ys * dy
    across = -xs * dy + ys * dx
    a0, a1 = float(along.min()), float(along.max())
    c0, c1 = float(across.min()), float(across.max())
    mid_a, mid_c = (a0 + a1) / 2, (c0 + c1) / 2
    centre = (mid_a * dx - mid_c * dy, mid_a * dy + mid_c * dx)
    return angle, centre, a1 - a0 + 1, c1 - c0 + 1


def find_lines(grey: Grey, dpi: float) -> list[Line]:
    """Return the candidate lines of a grey page (or region) rendered at ``dpi``."""
    ink = (grey < INK).astype(np.uint8)
    labels, stats, keep = _glyphs(ink, dpi)
    if not keep:
        return []
    lines: list[Line] = []
    for group in _link(labels, stats, keep):
        if len(group) > MAX_GLYPHS:
            continue
        x1 = min(int(stats[i, 0]) for i in group)
        y1 = min(int(stats[i, 1]) for i in group)
        x2 = max(int(stats[i, 0] + stats[i, 2]) for i in group)
        y2 = max(int(stats[i, 1] + stats[i, 3]) for i in group)
        size = float(np.median([max(stats[i, 2], stats[i, 3]) for i in group]))
        pad = math.ceil(_MARGIN * size) + 2
        bx1, by1 = max(0, x1 - pad), max(0, y1 - pad)
        bx2, by2 = min(grey.shape[1], x2 + pad), min(grey.shape[0], y2 + pad)
        local = labels[by1:by2, bx1:bx2]
        mask = np.isin(local, group).astype(np.uint8) * 255
        # The recogniser reads anti-aliased grey better than a hard mask: the run's pixels and their rim.
        rim = cv2.dilate(mask, np.ones((3, 3), np.uint8)) > 0
        ink = np.where(rim, grey[by1:by2, bx1:bx2], 255).astype(np.uint8)
        dist = cv2.distanceTransform(mask // 255, cv2.DIST_L2, 3)
        # A lone blob is read upright, so its strokes are weighed against its height: a bold "3x" whose
        # glyphs touch is one blob wider than tall, and against its width its strokes would seem light.
        weight = 2.0 * float(dist.max()) / (min(size, y2 - y1) if len(group) == 1 else size)
        crops: list[Grey] = []
        if len(group) == 1:
            if size < STEP_MM * dpi / 25.4 or weight < BOLD:
                continue  # a lone glyph is read only as a bold step number (page numbers: the text layer)
            # One glyph has no reading direction of its own: read it as printed, upright.
            crops.append(_crop(ink, ((x1 + x2) / 2 - bx1, (y1 + y2) / 2 - by1), (x2 - x1) + 2 * pad,
                               (y2 - y1) + 2 * pad, 0.0))
            angle = 0.0
        else:
            angle, centre, length, height = _axis(mask, stats, group, (bx1, by1))
            crops.append(_crop(ink, centre, length + 2 * pad, max(height, size) + 2 * pad, angle))
            if angle != 0.0:
                crops.append(_crop(ink, centre, length + 2 * pad, max(height, size) + 2 * pad, angle + 180.0))
        lines.append(Line((x1, y1, x2, y2), len(group), size, angle, weight, tuple(crops)))
    return lines
