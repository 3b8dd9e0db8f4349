"""Callouts: the framed detail boxes in which a manual repeats a part, larger, with its count ("4x").

What a callout shows is a part already drawn in the step (or the hardware of it): matched, it is a
second instance of that part, the false detection the paper's count check exists for, and the check
may then remove the real one (the weaker score, not the repeat, goes). So the template detector drops
what it finds inside a callout.

A callout is told by two things together, both as manuals draw them:
- **a frame**: an upright rectangle, possibly with rounded corners, whose four sides are long straight
  lines (a part drawn in perspective has slanted edges);
- **standing apart**: a band just inside the frame and one just outside it are blank but for a leader
  line. A callout holds its content (the part, the "4x") off its border and covers what lies behind
  it; an upright rectangle in a part's own drawing has the part's other faces and edges meeting it.

Sizes are millimetres on the page (:class:`~atsg.detect.config.CalloutConfig`), in pixels at the image's dpi.
"""

from __future__ import annotations

import cv2
import numpy as np

from .config import CalloutConfig, ipx
from .marks import Mask

Box = tuple[int, int, int, int]
_Segment = tuple[int, int, int]  # (start, end, position across)


def _segments(ink: Mask, length: int, horizontal: bool) -> list[_Segment]:
    """Return the straight upright lines of ``ink`` at least ``length`` long: (start, end, across)."""
    shape = (length, 1) if horizontal else (1, length)
    lines = cv2.morphologyEx(ink.astype(np.uint8), cv2.MORPH_OPEN, cv2.getStructuringElement(cv2.MORPH_RECT, shape))
    _, _, stats, _ = cv2.connectedComponentsWithStats(lines, connectivity=8)
    out = []
    for x, y, w, h, _area in stats[1:]:
        if horizontal:
            out.append((int(x), int(x + w), int(y + h // 2)))
        else:
            out.append((int(y), int(y + h), int(x + w // 2)))
    return out


class _Sizes:
    """The config's lengths in pixels at one dpi."""

    def __init__(self, config: CalloutConfig, dpi: float) -> None:
        self.config = config
        self.min_side = ipx(config.min_side_mm, dpi)
        self.corner = ipx(config.corner_mm, dpi)
        self.band = (ipx(config.band_mm[0], dpi), ipx(config.band_mm[1], dpi))


def _side(cols: list[_Segment], near: int, top: int, bottom: int, sizes: _Sizes) -> int | None:
    """Return where an upright line close to ``near`` (a rounded corner away at most) runs along most of
    ``top``..``bottom``, or None."""
    corner = sizes.corner
    slack = corner + int((bottom - top) * sizes.config.corner_slack)
    xs = [c[2] for c in cols if abs(c[2] - near) <= corner and c[0] <= top + slack and c[1] >= bottom - slack]
    return min(xs, key=lambda x: abs(x - near)) if xs else None


def _frames(ink: Mask, sizes: _Sizes) -> list[Box]:
    """Return the boxes of the upright rectangles whose four sides are drawn (see the module)."""
    height, width = ink.shape
    cfg, min_side, corner = sizes.config, sizes.min_side, sizes.corner
    rows = _segments(ink, max(min_side, round(cfg.side * width)), horizontal=True)
    cols = _segments(ink, max(min_side, round(cfg.side * height)), horizontal=False)
    frames: list[Box] = []
    for a in rows:
        for b in rows:
            top, bottom = a[2], b[2]
            if bottom - top < min_side or abs(a[0] - b[0]) > corner or abs(a[1] - b[1]) > corner:
                continue
            left = _side(cols, min(a[0], b[0]), top, bottom, sizes)
            right = _side(cols, max(a[1], b[1]), top, bottom, sizes)
            if left is not None and right is not None and right - left >= min_side \
                    and (right - left) * (bottom - top) <= cfg.max_area * width * height:
                frames.append((left, top, right, bottom))
    return frames


def _band_ink(ink: Mask, box: Box, near: int, far: int, corner: int) -> tuple[float, float]:
    """Return the share of drawn pixels in the strips ``near``..``far`` pixels inside the frame ``box``'s
    four straight sides, and in the same strips outside them (the corners, which may be rounded, left
    out; clipped to the image)."""
    x1, y1, x2, y2 = box
    a, b = x1 + corner, x2 - corner  # the straight part of the top and bottom sides
    c, d = y1 + corner, y2 - corner  # ... of the left and right sides
    inner = ((y1 + near, y1 + far, a, b), (y2 - far, y2 - near, a, b),
             (c, d, x1 + near, x1 + far), (c, d, x2 - far, x2 - near))
    outer = ((y1 - far, y1 - near, a, b), (y2 + near, y2 + far, a, b),
             (c, d, x1 - far, x1 - near), (c, d, x2 + near, x2 + far))
    h, w = ink.shape

    def share(strips: tuple[tuple[int, int, int, int], ...]) -> float:
        drawn = size = 0
        for top, bottom, left, right in strips:
            cut = ink[max(0, top):max(0, min(h, bottom + 1)), max(0, left):max(0, min(w, right + 1))]
            drawn += int(cut.sum())
            size += cut.size
        return drawn / max(size, 1)

    return share(inner), share(outer)


def callouts(ink: Mask, config: CalloutConfig, dpi: float) -> tuple[Box, ...]:
    """Return the boxes ``(x1, y1, x2, y2)`` of the callouts drawn in ``ink`` at ``dpi`` (see the module)."""
    sizes = _Sizes(config, dpi)
    near, far = sizes.band
    found = []
    for box in _frames(ink, sizes):
        inner, outer = _band_ink(ink, box, near, far, sizes.corner)
        x1, y1, x2, y2 = box
        holds = ink[y1 + far:y2 - far, x1 + far:x2 - far].any()
        if inner <= config.inner_ink and outer <= config.outer_ink and holds:
            found.append(box)
    return tuple(sorted(set(found)))


def inside(box: tuple[float, float, float, float], callout: Box, config: CalloutConfig) -> bool:
    """Return whether a detection's ``box`` is a repeat in ``callout``: most of it lies inside, and it
    fills at most half of the callout (a match as large as the frame is a part drawn as an upright
    rectangle, not a callout's content, which is drawn with margins beside its count)."""
    ix = max(0.0, min(box[2], callout[2]) - max(box[0], callout[0]))
    iy = max(0.0, min(box[3], callout[3]) - max(box[1], callout[1]))
    area = max(1e-9, (box[2] - box[0]) * (box[3] - box[1]))
    frame = (callout[2] - callout[0]) * (callout[3] - callout[1])
    return ix * iy >= config.content * area and area <= config.content_fill * frame
