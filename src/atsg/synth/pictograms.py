"""The wordless pictograms of flat-pack manuals, drawn flat on a page (for the ``ikea`` layout).

Tools needed (screwdriver, hex key, hammer, awl in a speech bubble), "do not assemble alone" (two people
fine, one person crossed out), "call us" (a person with a question, a telephone), the do/don't marks
(a tick, a cross) and plain text that may be turned (article numbers printed along a part).
Every function draws with Pillow at output resolution, takes page pixels and returns what it covers.
"""

from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw

from . import overlay

Box = tuple[float, float, float, float]
BLACK, WHITE = 0, 255


def _w(k: float, px: float) -> int:
    return max(1, round(px * k))


def tick(draw: ImageDraw.ImageDraw, centre: tuple[float, float], r: float, k: float) -> Box:
    """Draw a tick (the right way) in a circle of radius ``r``; return its box."""
    x, y = centre
    draw.ellipse([x - r, y - r, x + r, y + r], outline=BLACK, width=_w(k, 2.2))
    draw.line([(x - 0.5 * r, y), (x - 0.12 * r, y + 0.42 * r), (x + 0.55 * r, y - 0.45 * r)], fill=BLACK,
              width=_w(k, 3.0), joint="curve")
    return (x - r, y - r, x + r, y + r)


def cross(draw: ImageDraw.ImageDraw, centre: tuple[float, float], r: float, k: float) -> Box:
    """Draw a cross (the wrong way) in a circle of radius ``r``; return its box."""
    x, y = centre
    draw.ellipse([x - r, y - r, x + r, y + r], outline=BLACK, width=_w(k, 2.2))
    d = 0.45 * r
    draw.line([(x - d, y - d), (x + d, y + d)], fill=BLACK, width=_w(k, 3.0))
    draw.line([(x - d, y + d), (x + d, y - d)], fill=BLACK, width=_w(k, 3.0))
    return (x - r, y - r, x + r, y + r)


def person(draw: ImageDraw.ImageDraw, foot: tuple[float, float], h: float, k: float) -> Box:
    """Draw a standing person ``h`` tall, feet at ``foot``; return the box."""
    x, y = foot
    r = 0.11 * h
    head = (x, y - h + r)
    draw.ellipse([head[0] - r, head[1] - r, head[0] + r, head[1] + r], outline=BLACK, width=_w(k, 2.0))
    top, hip = y - h + 2.3 * r, y - 0.45 * h
    body = [(x - 0.2 * h, top), (x + 0.2 * h, top), (x + 0.16 * h, hip), (x - 0.16 * h, hip)]
    draw.polygon(body, outline=BLACK, width=_w(k, 2.0))
    draw.line([(x - 0.08 * h, hip), (x - 0.1 * h, y)], fill=BLACK, width=_w(k, 2.4))
    draw.line([(x + 0.08 * h, hip), (x + 0.1 * h, y)], fill=BLACK, width=_w(k, 2.4))
    return (x - 0.2 * h, y - h, x + 0.2 * h, y)


def _bubble(draw: ImageDraw.ImageDraw, box: Box, tail: tuple[float, float], k: float) -> None:
    x1, y1, x2, y2 = box
    draw.rounded_rectangle([x1, y1, x2, y2], radius=round(0.18 * (y2 - y1)), outline=BLACK, width=_w(k, 2.2),
                           fill=WHITE)
    mid = x1 + 0.25 * (x2 - x1)
    draw.polygon([(mid - 10 * k, y2 - 1), (mid + 14 * k, y2 - 1), tail], fill=WHITE)
    draw.line([(mid - 10 * k, y2), tail, (mid + 14 * k, y2)], fill=BLACK, width=_w(k, 2.2))


def _screwdriver(draw: ImageDraw.ImageDraw, box: Box, k: float, cross_tip: bool) -> None:
    x1, y1, x2, y2 = box
    cx, w = (x1 + x2) / 2, (x2 - x1)
    draw.rounded_rectangle([cx - 0.16 * w, y1, cx + 0.16 * w, y1 + 0.42 * (y2 - y1)], radius=round(0.08 * w),
                           outline=BLACK, width=_w(k, 2.0))
    draw.line([(cx, y1 + 0.42 * (y2 - y1)), (cx, y2)], fill=BLACK, width=_w(k, 4.0))
    if cross_tip:
        draw.line([(cx - 0.06 * w, y2 - 0.06 * w), (cx + 0.06 * w, y2 - 0.06 * w)], fill=BLACK, width=_w(k, 2.0))


def _hex_key(draw: ImageDraw.ImageDraw, box: Box, k: float) -> None:
    x1, y1, x2, y2 = box
    draw.line([(x1 + 0.2 * (x2 - x1), y1), (x1 + 0.2 * (x2 - x1), y2), (x2, y2)], fill=BLACK, width=_w(k, 5.0),
              joint="curve")


def _hammer(draw: ImageDraw.ImageDraw, box: Box, k: float) -> None:
    x1, y1, x2, y2 = box
    cx, w = (x1 + x2) / 2, x2 - x1
    draw.rectangle([x1, y1, x2, y1 + 0.22 * (y2 - y1)], outline=BLACK, width=_w(k, 2.0))
    draw.rectangle([cx - 0.08 * w, y1 + 0.22 * (y2 - y1), cx + 0.08 * w, y2], outline=BLACK, width=_w(k, 2.0))


def _awl(draw: ImageDraw.ImageDraw, box: Box, k: float) -> None:
    x1, y1, x2, y2 = box
    cx, w = (x1 + x2) / 2, x2 - x1
    draw.ellipse([cx - 0.18 * w, y1, cx + 0.18 * w, y1 + 0.4 * (y2 - y1)], outline=BLACK, width=_w(k, 2.0))
    draw.line([(cx, y1 + 0.4 * (y2 - y1)), (cx, y2)], fill=BLACK, width=_w(k, 2.0))


TOOLS = {"screwdriver": lambda d, b, k: _screwdriver(d, b, k, True),
         "flat screwdriver": lambda d, b, k: _screwdriver(d, b, k, False),
         "hex key": _hex_key, "hammer": _hammer, "awl": _awl}


def tools_needed(draw: ImageDraw.ImageDraw, box: Box, tools: list[str], k: float) -> Box:
    """Draw the tools-needed panel in ``box``: a person, and the ``tools`` (names of :data:`TOOLS`) in a
    speech bubble beside the head. Return the box drawn."""
    x1, y1, x2, y2 = box
    h = y2 - y1
    person(draw, (x1 + 0.12 * h, y2), 0.8 * h, k)
    bx1, by1, bx2, by2 = x1 + 0.35 * h, y1, x2, y1 + 0.62 * h
    _bubble(draw, (bx1, by1, bx2, by2), (x1 + 0.25 * h, y1 + 0.4 * h), k)
    n = max(1, len(tools))
    cell = (bx2 - bx1) / n
    for i, name in enumerate(tools):
        cx = bx1 + (i + 0.5) * cell
        tw = min(0.5 * cell, 0.3 * h)
        TOOLS[name](draw, (cx - tw / 2, by1 + 0.12 * (by2 - by1), cx + tw / 2, by2 - 0.12 * (by2 - by1)), k)
    return box


def not_alone(draw: ImageDraw.ImageDraw, box: Box, k: float) -> Box:
    """Draw "do not assemble alone": one person with a cross, two people with a tick."""
    x1, y1, x2, y2 = box
    h = y2 - y1
    w = x2 - x1
    person(draw, (x1 + 0.15 * w, y2), 0.75 * h, k)
    cross(draw, (x1 + 0.15 * w, y1 + 0.1 * h), 0.1 * h, k)
    person(draw, (x1 + 0.55 * w, y2), 0.75 * h, k)
    person(draw, (x1 + 0.8 * w, y2), 0.75 * h, k)
    tick(draw, (x1 + 0.675 * w, y1 + 0.1 * h), 0.1 * h, k)
    return box


def call_us(draw: ImageDraw.ImageDraw, box: Box, k: float) -> Box:
    """Draw "call us": a person with a question mark, and a telephone."""
    x1, y1, x2, y2 = box
    h, w = y2 - y1, x2 - x1
    person(draw, (x1 + 0.2 * w, y2), 0.75 * h, k)
    overlay.text(draw, (x1 + 0.38 * w, y1 + 0.05 * h), "?", 1, size=0.3 * h, bold=True)
    cx, cy, r = x1 + 0.75 * w, y1 + 0.55 * h, 0.22 * h
    draw.rounded_rectangle([cx - r, cy - 0.4 * r, cx + r, cy + r], radius=round(0.3 * r), outline=BLACK,
                           width=_w(k, 2.2))
    draw.arc([cx - 1.1 * r, cy - 1.3 * r, cx + 1.1 * r, cy + 0.2 * r], 200, 340, fill=BLACK, width=_w(k, 5.0))
    for i in range(3):
        for j in range(3):
            px, py = cx - 0.4 * r + i * 0.4 * r, cy + 0.05 * r + j * 0.28 * r
            draw.ellipse([px - 1.5 * k, py - 1.5 * k, px + 1.5 * k, py + 1.5 * k], fill=BLACK)
    return box


def _print(draw: ImageDraw.ImageDraw, xy: tuple[float, float], s: str, size: float, bold: bool) -> Box:
    f = overlay.font(max(1, round(size)))
    # Bold by a stroke of a 22nd of the size: none below 22 px, where a stroke fills the digits' holes
    # (a "6" turns into a blot) and a reader could not tell 6, 8 and 0 apart.
    stroke = int(size / 22) if bold else 0
    draw.text(xy, s, fill=BLACK, font=f, stroke_width=stroke, stroke_fill=BLACK)
    x1, y1, x2, y2 = draw.textbbox(xy, s, font=f, stroke_width=stroke)
    return (float(x1), float(y1), float(x2), float(y2))


def text(page: Image.Image, xy: tuple[float, float], s: str, size: float, *, bold: bool = False,
         angle: float = 0.0) -> Box:
    """Draw ``s`` on ``page`` with its top-left at ``xy``, turned by ``angle`` degrees (anticlockwise);
    return the box of its ink on the page."""
    if not angle:
        box = _print(ImageDraw.Draw(page), xy, s, size, bold)
        bx1, by1, bx2, by2 = (max(0, round(v)) for v in box)
        return ink_of(page.crop((bx1, by1, bx2, by2)), (bx1, by1))
    probe = Image.new("L", (1, 1), WHITE)
    *_, x2, y2 = _print(ImageDraw.Draw(probe), (0, 0), s, size, bold)
    pad = 2
    sub = Image.new("L", (math.ceil(x2) + 2 * pad, math.ceil(y2) + 2 * pad), WHITE)
    _print(ImageDraw.Draw(sub), (pad, pad), s, size, bold)
    turned = sub.rotate(angle, resample=Image.Resampling.BICUBIC, expand=True, fillcolor=WHITE)
    x, y = darken(page, turned, xy)
    return ink_of(turned, (x, y))


def text_ink(s: str, size: float, *, bold: bool = False, angle: float = 0.0) -> Box:
    """Return the box of the ink :func:`text` prints, relative to the ``xy`` it is given."""
    probe = Image.new("L", (1, 1), WHITE)
    *_, x2, y2 = _print(ImageDraw.Draw(probe), (0, 0), s, size, bold)
    side = 2 * math.ceil(x2 + y2) + 8
    x1, y1, x2, y2 = text(Image.new("L", (side, side), WHITE), (0, 0), s, size, bold=bold, angle=angle)
    return x1, y1, x2, y2


def darken(page: Image.Image, img: Image.Image, at: tuple[float, float]) -> tuple[int, int]:
    """Lay line art ``img`` on ``page`` at ``at`` (top left), keeping the darker pixel (white is
    see-through) and cutting what falls off the page; return where it went."""
    x, y = round(at[0]), round(at[1])
    sx, sy = max(0, -x), max(0, -y)
    ex, ey = min(img.width, page.width - x), min(img.height, page.height - y)
    if ex > sx and ey > sy:
        part = np.asarray(img.convert("L").crop((sx, sy, ex, ey)))
        under = np.asarray(page.crop((x + sx, y + sy, x + ex, y + ey)))
        page.paste(Image.fromarray(np.minimum(under, part)), (x + sx, y + sy))
    return x, y


def ink_of(img: Image.Image, at: tuple[int, int]) -> Box:
    """Return the box of the dark pixels of ``img`` placed at ``at`` on a page (``img``'s box if none)."""
    a = np.asarray(img) < 160
    rows, cols = np.nonzero(a.any(axis=1))[0], np.nonzero(a.any(axis=0))[0]
    if not len(rows):
        return (at[0], at[1], at[0] + img.width, at[1] + img.height)
    return (at[0] + int(cols[0]), at[1] + int(rows[0]), at[0] + int(cols[-1]) + 1, at[1] + int(rows[-1]) + 1)
