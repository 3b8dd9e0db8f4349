"""The pages of an ``ikea``-style manual that hold no step: the cover, the pictograms (information, tools
needed) and the inventory of hardware, each item with its printed count and article number.

Each function draws on a page and returns what it printed (text runs for the optional text layer, the
inventory's items with their boxes), all in page pixels.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw

from . import pictograms
from .callouts import article_text
from .camera import Camera
from .geometry import Array, Mesh
from .ikea_record import InventoryItem, TextRun
from .manual import mesh_drawing

Box = tuple[float, float, float, float]
Look = tuple[Array, tuple[float, float]]
Drawing = tuple[Image.Image, Box]


def fitted_drawing(mesh: Mesh, look: Look, k: float, scale: float, most: tuple[float, float]) -> Drawing:
    """Return ``mesh`` drawn at ``scale`` pixels per millimetre, or smaller where it would not fit in
    ``most`` (width, height) pixels."""
    turn, view = look
    pts = mesh.vertices @ turn.T
    unit = Camera(*view).project(pts)
    span = np.maximum(unit[:, :2].max(axis=0) - unit[:, :2].min(axis=0), 1e-6)
    fit = min(scale, (most[0] - 14 * k) / span[0], (most[1] - 14 * k) / span[1])
    return mesh_drawing(mesh, max(fit, 1e-3), k, look)


def page_number(page: Image.Image, n: int, k: float) -> TextRun:
    """Print the page number at the bottom, as manuals do."""
    box = pictograms.text(page, (page.width / 2 - 6 * k, page.height - 0.035 * page.height), str(n), 14 * k)
    return TextRun(str(n), box)


def cover(page: Image.Image, title: str, art: Image.Image, k: float) -> list[TextRun]:
    """Draw the cover: the product's name, large, and the finished product."""
    mx = 0.08 * page.width
    box = pictograms.text(page, (mx, 0.07 * page.height), title.upper(), 54 * k, bold=True)
    room = (page.width - 2 * mx, 0.7 * page.height)
    fit = min(1.0, room[0] / art.width, room[1] / art.height)
    img = art.resize((max(1, round(art.width * fit)), max(1, round(art.height * fit))), Image.Resampling.LANCZOS)
    pictograms.darken(page, img, ((page.width - img.width) / 2, 0.2 * page.height))
    return [TextRun(title.upper(), box)]


def info(page: Image.Image, box: Box, k: float) -> None:
    """Draw the information panels in ``box``: do not assemble alone, call us when in doubt."""
    x1, y1, x2, y2 = box
    h = min(0.42 * (y2 - y1), 0.5 * (x2 - x1))
    draw = ImageDraw.Draw(page)
    pictograms.not_alone(draw, (x1, y1, x1 + 1.4 * h, y1 + h), k)
    pictograms.call_us(draw, (x2 - 1.3 * h, y1 + 1.25 * h, x2, y1 + 2.25 * h), k)


def tools(page: Image.Image, box: Box, names: list[str], k: float) -> None:
    """Draw the tools-needed panel in ``box``."""
    pictograms.tools_needed(ImageDraw.Draw(page), box, names, k)


@dataclass(frozen=True, slots=True)
class Hardware:
    """What the inventory draws of one item: its type (None for a tool), description, count, article, and
    the mesh and look it is drawn from."""

    type: str | None
    what: str
    count: int
    article: str
    fastener: bool
    mesh: Mesh
    look: Look
    scale: float  # pixels per millimetre it would like to be drawn at


def inventory(page: Image.Image, page_no: int, box: Box, items: list[Hardware], k: float,
              rng: random.Random) -> tuple[list[InventoryItem], list[TextRun]]:
    """Draw the inventory in ``box``: each item once, in a grid, with "Nx" and its article number."""
    x1, y1, x2, y2 = box
    n = len(items)
    cols = max(1, min(n, 3 if n <= 6 else 4))
    rows = math.ceil(n / cols)
    cw, ch = (x2 - x1) / cols, min((y2 - y1) / max(rows, 1), 0.26 * page.height)
    out: list[InventoryItem] = []
    runs: list[TextRun] = []
    for slot, it in enumerate(items):
        cx1, cy1 = x1 + (slot % cols) * cw, y1 + (slot // cols) * ch
        img, pbox = fitted_drawing(it.mesh, it.look, k, it.scale, (0.75 * cw, 0.62 * ch))
        ox = cx1 + (cw - (pbox[2] - pbox[0])) / 2 - pbox[0]
        oy = cy1 + 0.08 * ch + (0.62 * ch - (pbox[3] - pbox[1])) / 2 - pbox[1]
        px, py = pictograms.darken(page, img, (ox, oy))
        drawn = (px + pbox[0], py + pbox[1], px + pbox[2], py + pbox[3])
        label_y = drawn[3] + rng.uniform(8, 24) * k
        label = f"{it.count}x"  # printed, and in the text layer and the truth, as one string
        # Under its drawing, as manuals print it (never off at the cell's edge, nearer another drawing).
        label_x = max(cx1, drawn[0] + rng.uniform(-0.15, 0.35) * (drawn[2] - drawn[0]))
        count_box = pictograms.text(page, (label_x, label_y), label, 24 * k, bold=True)
        if rng.random() < 0.5:  # after the count
            article_box = article_text(page, (count_box[2] + rng.uniform(14, 40) * k, label_y + rng.uniform(2, 10) * k),
                                       it.article, k, rng)
        else:  # beside the drawing's foot, as the real inventories print it
            article_box = article_text(page, (drawn[2] + rng.uniform(4, 12) * k, drawn[3]), it.article, k, rng,
                                       (0.0, 1.0))
        runs += [TextRun(label, count_box), TextRun(it.article, article_box)]
        out.append(InventoryItem(it.type, it.what, it.count, it.article, it.fastener, page_no, drawn, count_box,
                                 article_box))
    return out, runs


def describe(name: str, mesh_kinds: tuple[str, ...]) -> str:
    """Return an inventory item's description from its type and the kinds of its shape."""
    return name.replace("_", " ") + (f" ({', '.join(mesh_kinds)})" if mesh_kinds else "")
