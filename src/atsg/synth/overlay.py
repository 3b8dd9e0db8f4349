"""The 2D marks drawn over the line art: arrows, dashed insertion paths, turn arrows, text, frames.

Every function draws on a Pillow ``ImageDraw`` of a canvas ``ss`` times the output resolution and
takes its coordinates and sizes in output pixels, so marks are anti-aliased with the rest when the
canvas is reduced. Arrows get a white halo, as manuals draw them, so they read over the parts.
The font is Pillow's bundled one (``ImageFont.load_default``); nothing is fetched.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from functools import cache

from PIL import ImageDraw, ImageFont

Point = tuple[float, float]
BLACK, WHITE = 0, 255


@cache
def font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """Return Pillow's bundled font at ``size`` pixels."""
    return ImageFont.load_default(size=size)


def _s(p: Point, ss: int) -> tuple[float, float]:
    return (p[0] * ss, p[1] * ss)


def _head(tip: Point, back: Point, length: float, width: float) -> list[Point]:
    dx, dy = tip[0] - back[0], tip[1] - back[1]
    n = math.hypot(dx, dy) or 1.0
    ux, uy = dx / n, dy / n
    bx, by = tip[0] - ux * length, tip[1] - uy * length
    return [tip, (bx - uy * width / 2, by + ux * width / 2), (bx + uy * width / 2, by - ux * width / 2)]


def polyline_arrow(draw: ImageDraw.ImageDraw, points: Sequence[Point], ss: int, *, width: float = 2.4,
                   head: float = 12.0, halo: float = 2.5, dashed: bool = False) -> None:
    """Draw a (possibly curved) arrow along ``points``, its head at the last point."""
    if len(points) < 2:
        return
    tip = points[-1]
    back = next((p for p in reversed(points[:-1]) if math.dist(p, tip) >= head * 0.8), points[0])
    tri = _head(tip, back, head, head * 0.8)
    # The shaft stops inside the head, so its square end does not poke out of the point.
    base = ((tri[1][0] + tri[2][0]) / 2, (tri[1][1] + tri[2][1]) / 2)
    shaft = [*points[:-1], base]
    pts = [_s(p, ss) for p in shaft]
    draw.line(pts, fill=WHITE, width=round((width + 2 * halo) * ss), joint="curve")
    draw.polygon([_s(p, ss) for p in _head(tip, back, head + halo * 1.6, head * 0.8 + halo * 2)], fill=WHITE)
    if dashed:
        for a, b in _dashes(shaft, 7.0, 4.5):
            draw.line([_s(a, ss), _s(b, ss)], fill=BLACK, width=round(width * ss))
    else:
        draw.line(pts, fill=BLACK, width=round(width * ss), joint="curve")
    draw.polygon([_s(p, ss) for p in tri], fill=BLACK)


def arrow(draw: ImageDraw.ImageDraw, start: Point, end: Point, ss: int, *, width: float = 2.6,
          head: float = 14.0) -> None:
    """Draw a straight arrow from ``start`` to ``end``."""
    polyline_arrow(draw, [start, end], ss, width=width, head=head)


def _dashes(points: Sequence[Point], dash: float, gap: float) -> list[tuple[Point, Point]]:
    out: list[tuple[Point, Point]] = []
    on, left = True, dash
    for a, b in itertools.pairwise(points):
        seg = math.dist(a, b)
        pos = 0.0
        while seg - pos > 1e-9:
            step = min(left, seg - pos)
            t0, t1 = pos / seg, (pos + step) / seg
            if on:
                out.append(((a[0] + (b[0] - a[0]) * t0, a[1] + (b[1] - a[1]) * t0),
                            (a[0] + (b[0] - a[0]) * t1, a[1] + (b[1] - a[1]) * t1)))
            pos += step
            left -= step
            if left <= 1e-9:
                on = not on
                left = dash if on else gap
    return out


def dashed(draw: ImageDraw.ImageDraw, start: Point, end: Point, ss: int, *, width: float = 1.3,
           dash: float = 6.0, gap: float = 4.0) -> None:
    """Draw a dashed line (a fastener's way into its hole) with a thin white halo."""
    for a, b in _dashes([start, end], dash, gap):
        draw.line([_s(a, ss), _s(b, ss)], fill=WHITE, width=round((width + 2.0) * ss))
    for a, b in _dashes([start, end], dash, gap):
        draw.line([_s(a, ss), _s(b, ss)], fill=BLACK, width=round(width * ss))


def text(draw: ImageDraw.ImageDraw, xy: Point, s: str, ss: int, *, size: float = 18.0, bold: bool = False,
         anchor: str = "la") -> tuple[float, float, float, float]:
    """Draw ``s`` at ``xy``; return its box in output pixels."""
    f = font(max(1, round(size * ss)))
    stroke = max(1, round(size * ss / 28)) if bold else 0
    draw.text(_s(xy, ss), s, fill=BLACK, font=f, anchor=anchor, stroke_width=stroke, stroke_fill=BLACK)
    x1, y1, x2, y2 = draw.textbbox(_s(xy, ss), s, font=f, anchor=anchor, stroke_width=stroke)
    return (x1 / ss, y1 / ss, x2 / ss, y2 / ss)


def frame(draw: ImageDraw.ImageDraw, box: tuple[float, float, float, float], ss: int, *, width: float = 2.0,
          radius: float = 10.0, fill: bool = True) -> None:
    """Draw a box with a rounded black border (an inset's frame, white inside when ``fill``)."""
    draw.rounded_rectangle([_s(box[:2], ss), _s(box[2:], ss)], radius=radius * ss, fill=WHITE if fill else None,
                           outline=BLACK, width=round(width * ss))


def circle(draw: ImageDraw.ImageDraw, centre: Point, r: float, ss: int, *, width: float = 1.6) -> None:
    """Draw a circle (the spot an inset details)."""
    x, y = centre
    draw.ellipse([_s((x - r, y - r), ss), _s((x + r, y + r), ss)], outline=BLACK, width=round(width * ss))


def line(draw: ImageDraw.ImageDraw, start: Point, end: Point, ss: int, *, width: float = 1.4) -> None:
    draw.line([_s(start, ss), _s(end, ss)], fill=BLACK, width=round(width * ss))


def turn_over(draw: ImageDraw.ImageDraw, centre: Point, r: float, ss: int) -> None:
    """Draw the curved "turn it over" arrow: a half circle ending in a head."""
    pts = [(centre[0] + r * math.cos(math.radians(a)), centre[1] - r * 0.55 * math.sin(math.radians(a)))
           for a in range(200, -21, -10)]
    polyline_arrow(draw, pts, ss, width=3.0, head=16.0)
