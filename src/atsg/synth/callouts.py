"""Callouts and do/don't insets of flat-pack manuals, drawn on a page (for the ``ikea`` layout).

A **callout** shows one piece of hardware large, in a zoom circle or a framed box, with the count the
step uses ("4x") and its article number (sometimes tiny or turned, sometimes left out). A **do/don't
inset** shows two pieces of hardware side by side, the right one ticked and the wrong one crossed, with
their article numbers but no count. Both return what they drew, in page pixels, for the truth.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from PIL import Image, ImageDraw

from . import pictograms

Box = tuple[float, float, float, float]
BLACK = 0


@dataclass(frozen=True, slots=True)
class Callout:
    """A drawn callout: the part it shows (``part_box`` its drawing), the printed count and article."""

    type: str
    count: int | None
    article: str | None
    shape: str  # "circle" or "box"
    box: Box
    part_box: Box
    count_box: Box | None
    article_box: Box | None


@dataclass(frozen=True, slots=True)
class DoDont:
    """A drawn do/don't inset: the right and the wrong part (types, articles, drawn boxes)."""

    box: Box
    right: tuple[str, str, Box]
    wrong: tuple[str, str, Box]
    article_boxes: tuple[tuple[str, Box], ...] = ()  # each printed article and its box


# Font sizes in pixels at 150 dpi: digits about 2 mm tall, the tiny ones 1.5 mm. The three real manuals
# print theirs 2.0-2.3 mm tall (12-13.5 px at 150 dpi); 1 mm digits (6 px), which this layout once drew,
# are printed by none and cannot be read at 150 dpi by anyone.
ARTICLE_SIZE, TINY_ARTICLE_SIZE = 16.0, 12.0


def article_style(rng: random.Random) -> tuple[float, float]:
    """Return an article number's font size (pixels at 150 dpi) and angle: mostly upright, sometimes
    tiny, sometimes turned."""
    style = rng.random()
    size = TINY_ARTICLE_SIZE if style < 0.2 else ARTICLE_SIZE
    angle = rng.choice((90.0, -90.0, 30.0, -35.0)) if 0.2 <= style < 0.4 else 0.0
    return size, angle


def article_text(page: Image.Image, xy: tuple[float, float], article: str, k: float,
                 rng: random.Random, anchor: tuple[float, float] = (0.0, 0.0)) -> Box:
    """Print an article number (:func:`article_style`) with the point of its ink box at ``anchor``
    (fractions of its width and height: (0, 0) its top left, (1, 1) its bottom right) at ``xy``; return
    its ink box."""
    size, angle = article_style(rng)
    ink = pictograms.text_ink(article, size * k, angle=angle)
    at = (xy[0] - ink[0] - anchor[0] * (ink[2] - ink[0]), xy[1] - ink[1] - anchor[1] * (ink[3] - ink[1]))
    return pictograms.text(page, at, article, size * k, angle=angle)


def draw_callout(page: Image.Image, drawing: tuple[Image.Image, Box], type_: str, count: int | None,
                 article: str | None, box: Box, shape: str, k: float, rng: random.Random) -> Callout:
    """Draw a callout of ``drawing`` (the part drawn alone, and its box in that image) in ``box``."""
    draw = ImageDraw.Draw(page)
    x1, y1, x2, y2 = box
    if shape == "circle":
        d = min(x2 - x1, y2 - y1)
        cx, cy = (x1 + x2) / 2, (y1 + y2) / 2
        outline = (cx - d / 2, cy - d / 2, cx + d / 2, cy + d / 2)
        draw.ellipse(outline, outline=BLACK, fill=255, width=max(1, round(2.5 * k)))
    else:
        outline = box
        draw.rounded_rectangle(outline, radius=round(8 * k), outline=BLACK, fill=255, width=max(1, round(2.2 * k)))
    img, pbox = drawing
    ox = (outline[0] + outline[2]) / 2 - (pbox[0] + pbox[2]) / 2
    oy = (outline[1] + outline[3]) / 2 - (pbox[1] + pbox[3]) / 2
    px, py = pictograms.darken(page, img, (ox, oy))
    part_box = (px + pbox[0], py + pbox[1], px + pbox[2], py + pbox[3])
    count_box = article_box = None
    if count is not None:  # beside the circle's lower left, or inside the box's top left
        at = ((outline[0] - 4 * k, outline[3] - 22 * k) if shape == "circle"
              else (outline[0] + 8 * k, outline[1] + 6 * k))
        count_box = pictograms.text(page, at, f"{count}x", 20 * k, bold=True)
    if article is not None:  # inside the box's lower right (never across its outline), or by the circle's
        article_box = (article_text(page, (outline[2] - 8 * k, outline[3] - 6 * k), article, k, rng, (1.0, 1.0))
                       if shape == "box" else article_text(page, (outline[2] - 40 * k, outline[3] - 4 * k), article,
                                                           k, rng))
    return Callout(type_, count, article, shape, outline, part_box, count_box, article_box)


def draw_do_dont(page: Image.Image, right: tuple[str, str, tuple[Image.Image, Box]],
                 wrong: tuple[str, str, tuple[Image.Image, Box]], box: Box, k: float, rng: random.Random) -> DoDont:
    """Draw a do/don't inset in ``box``: ``right`` and ``wrong`` are (type, article, drawing); which side
    each goes on is the random source's."""
    draw = ImageDraw.Draw(page)
    draw.rectangle(box, outline=BLACK, fill=255, width=max(1, round(1.8 * k)))
    x1, y1, x2, y2 = box
    sides = [(right, True), (wrong, False)]
    rng.shuffle(sides)
    out: dict[bool, tuple[str, str, Box]] = {}
    printed: list[tuple[str, Box]] = []
    for i, ((type_, article, (img, pbox)), good) in enumerate(sides):
        cx = x1 + (i + 0.5) * (x2 - x1) / 2
        cy = y1 + 0.45 * (y2 - y1)
        px, py = pictograms.darken(page, img, (cx - (pbox[0] + pbox[2]) / 2, cy - (pbox[1] + pbox[3]) / 2))
        printed.append((article, pictograms.text(page, (cx - 26 * k, y2 - 20 * k), article, 12 * k)))
        mark = pictograms.tick if good else pictograms.cross
        mark(draw, (cx + 0.3 * (x2 - x1) / 2, y1 + 16 * k), 11 * k, k)
        out[good] = (type_, article, (px + pbox[0], py + pbox[1], px + pbox[2], py + pbox[3]))
    return DoDont(box, out[True], out[False], tuple(printed))
