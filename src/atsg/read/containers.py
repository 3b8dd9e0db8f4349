"""Callout containers: the zoom circles and the upright frames that hold a detail with its "Nx".

Circles are found by OpenCV's gradient Hough transform (the ``ALT`` variant, which scores how round
and complete each circle is) on the page at half resolution; frames are closed ink outlines that are
rectangles (four corners, filling their box). Radii and sides are in millimetres, so any dpi will do.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .glyphs import INK, Grey

CIRCLE = "circle"
FRAME = "frame"
MIN_RADIUS_MM, MAX_RADIUS_MM = 6.0, 40.0
MIN_FRAME_MM = 10.0
REFIT_MM, RING_MM = 1.35, 1.0
_ROUND = 0.75  # the ALT transform's circle-perfectness threshold
Box = tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class Container:
    """A zoom circle (``centre`` and ``radius`` set) or a frame, with its box in page pixels."""

    kind: str
    box: Box
    centre: tuple[float, float]
    radius: float

    def holds(self, point: tuple[float, float], grow: float = 1.0) -> bool:
        """Return whether ``point`` lies inside (a circle grown ``grow`` times)."""
        x, y = point
        if self.kind == CIRCLE:
            return bool(np.hypot(x - self.centre[0], y - self.centre[1]) < self.radius * grow)
        return self.box[0] <= x <= self.box[2] and self.box[1] <= y <= self.box[3]

    def gap(self, box: Box) -> float:
        """Return how far ``box``'s centre lies outside the outline (0 inside, in pixels)."""
        x, y = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
        if self.kind == CIRCLE:
            return max(0.0, float(np.hypot(x - self.centre[0], y - self.centre[1])) - self.radius)
        dx = max(self.box[0] - x, 0.0, x - self.box[2])
        dy = max(self.box[1] - y, 0.0, y - self.box[3])
        return float(np.hypot(dx, dy))


def circles(grey: Grey, dpi: float) -> list[Container]:
    """Return the zoom circles drawn on a grey page at ``dpi``."""
    small = cv2.resize(grey, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
    px = dpi / 25.4 / 2
    found = cv2.HoughCircles(small, cv2.HOUGH_GRADIENT_ALT, dp=1, minDist=MIN_RADIUS_MM * px, param1=150,
                             param2=_ROUND, minRadius=round(MIN_RADIUS_MM * px), maxRadius=round(MAX_RADIUS_MM * px))
    out = []
    for x, y, r in ([] if found is None else found[0]):
        cx, cy, rr = 2 * float(x), 2 * float(y), 2 * float(r)
        out.append(Container(CIRCLE, (cx - rr, cy - rr, cx + rr, cy + rr), (cx, cy), rr))
    return out


def frames(grey: Grey, dpi: float) -> list[Container]:
    """Return the upright rectangular frames drawn on a grey page at ``dpi`` (each outline once)."""
    ink = (grey < INK).astype(np.uint8)
    contours, _ = cv2.findContours(ink, cv2.RETR_LIST, cv2.CHAIN_APPROX_SIMPLE)
    side = MIN_FRAME_MM * dpi / 25.4
    height, width = grey.shape
    out: list[Container] = []
    for c in contours:
        x, y, w, h = cv2.boundingRect(c)
        if w < side or h < side or w * h > 0.5 * width * height:
            continue
        corners = cv2.approxPolyDP(c, 0.02 * cv2.arcLength(c, True), True)
        if len(corners) != 4 or cv2.contourArea(c) < 0.85 * w * h:
            continue
        box = (float(x), float(y), float(x + w), float(y + h))
        # The outline's inner and outer edges are both contours: keep one.
        if not any(abs(o.box[0] - box[0]) + abs(o.box[1] - box[1]) + abs(o.box[2] - box[2]) + abs(o.box[3] - box[3])
                   < 0.5 * side for o in out):
            out.append(Container(FRAME, box, (x + w / 2, y + h / 2), 0.0))
    return out


def rim(grey: Grey, circle: Container, dpi: float) -> tuple[float, float]:
    """Return how much of a circle's rim is drawn, and how much of the rings :data:`RING_MM` inside and
    outside it (the larger): of 360 points round each, those on ink (within a pixel), at the centre and
    radius within :data:`REFIT_MM` of the found ones that put the most on the rim (the Hough circle is
    found at half resolution and is off by a few pixels). A zoom circle's rim is drawn all round but
    where a leader or its detail breaks it, with white on both sides; the gradient transform also finds
    circles on the corners of boards and on the ellipses of round parts, where less of the rim is ink,
    or the drawing goes on beside it."""
    px = dpi / 25.4
    reach, step = max(1, round(REFIT_MM * px)), max(1, round(REFIT_MM * px / 4))
    # Only the crop round the circle is looked at (every radius and centre tried, the ring outside, a
    # pixel for the dilation): dilating the whole page for each circle cost a page's work per circle.
    margin = circle.radius + 2 * reach + RING_MM * px + 2
    ox, oy = max(0, int(circle.centre[0] - margin)), max(0, int(circle.centre[1] - margin))
    crop = grey[oy:int(circle.centre[1] + margin) + 1, ox:int(circle.centre[0] + margin) + 1]
    ink = np.asarray(cv2.dilate((crop < INK).astype(np.uint8), np.ones((3, 3), np.uint8)), np.uint8)
    h, w = ink.shape
    turn = np.linspace(0.0, 2 * np.pi, 360, endpoint=False)
    cos, sin = np.cos(turn), np.sin(turn)

    def share(cx: float, cy: float, r: float) -> float:
        xs, ys = np.round(cx - ox + r * cos).astype(np.int64), np.round(cy - oy + r * sin).astype(np.int64)
        seen = (xs >= 0) & (xs < w) & (ys >= 0) & (ys < h)
        return float((ink[ys[seen], xs[seen]] > 0).sum()) / len(turn)

    offsets = np.arange(-reach, reach + 1, step)
    best = (-1.0, 0, 0, 0)
    for grow in offsets:  # every centre at once for each radius: the share of the rim on ink
        r = circle.radius + float(grow)
        xs = np.round((circle.centre[0] + offsets.astype(np.float64))[:, None] - ox + r * cos).astype(np.int64)
        ys = np.round((circle.centre[1] + offsets.astype(np.float64))[:, None] - oy + r * sin).astype(np.int64)
        inx, iny = (xs >= 0) & (xs < w), (ys >= 0) & (ys < h)
        hit_x = np.where(inx, xs, 0)[:, None, :]  # [dx, dy, point]
        hit_y = np.where(iny, ys, 0)[None, :, :]
        on_ink = (ink[hit_y, hit_x] > 0) & inx[:, None, :] & iny[None, :, :]
        shares = on_ink.sum(axis=2) / len(turn)
        for i, j in zip(*np.nonzero(shares == shares.max()), strict=True):
            best = max(best, (float(shares[i, j]), int(offsets[i]), int(offsets[j]), int(grow)))
    on, dx, dy, dr = best
    cx, cy, r = circle.centre[0] + dx, circle.centre[1] + dy, circle.radius + dr
    return on, max(share(cx, cy, r - RING_MM * px), share(cx, cy, r + RING_MM * px))


def containers(grey: Grey, dpi: float) -> list[Container]:
    """Return the page's zoom circles and frames."""
    return circles(grey, dpi) + frames(grey, dpi)
