"""Laying out a whole manual: a parts-list page, then the steps, several to a page between white gutters.

:func:`synthesize` is the generator's pure entry point: product in, a :class:`SynthManual` out (page
images, where each instruction image lies on its page, what each shows, the true units, the catalog and
the template crops). The parts list draws each part once with its count ("8x"), at about the scale the
steps draw it (so that a template cut from it matches the steps), in rows that fit the page.
"""

from __future__ import annotations

import random
import statistics
from dataclasses import dataclass, field

import numpy as np
from PIL import Image, ImageDraw

from ..catalog import Catalog
from . import overlay
from .camera import Camera
from .draw import Solid, render, to_image, visible_boxes
from .geometry import Array, Mesh
from .ikea_record import IkeaRecord
from .product import Product
from .scene import Play, play
from .stepimage import SS, Box, Drawn, Obj, draw_step

A4 = (8.27, 11.69)  # inches
PARTS_VIEW = (-58.0, 26.0)


@dataclass(frozen=True, slots=True, eq=False)
class Placed:
    """An instruction image on its page: ``region`` in page pixels; objects are relative to it."""

    page: int  # 1-based
    region: tuple[int, int, int, int]
    kind: str  # "parts" or "step"
    objects: tuple[Obj, ...]
    repeat: int = 1  # "Nx" beside the step
    step: int | None = None  # the printed step number, where the layout records it
    name: str = ""  # the image's name, where the layout gives one (else parts / step-N)


@dataclass(frozen=True, slots=True, eq=False)
class SynthManual:
    product: str
    dpi: int
    seed: int
    pages: tuple[Image.Image, ...]
    images: tuple[Placed, ...]
    units: tuple[tuple[int, str, str, str], ...]  # (step image, motion, main, part)
    catalog: Catalog
    templates: dict[str, tuple[int, Box]]  # type -> (page, box on it)
    drawings: dict[str, Image.Image] = field(default_factory=dict)  # templates drawn apart from any page
    record: IkeaRecord | None = None  # what the ``ikea`` layout drew where (its truth, its text layer)


def ink_box(img: Image.Image, pad: float) -> tuple[int, int, int, int]:
    a = np.asarray(img) < 250
    rows, cols = np.nonzero(a.any(axis=1))[0], np.nonzero(a.any(axis=0))[0]
    if not len(rows):
        return (0, 0, img.width, img.height)
    p = round(pad)
    return (max(0, int(cols[0]) - p), max(0, int(rows[0]) - p), min(img.width, int(cols[-1]) + 1 + p),
            min(img.height, int(rows[-1]) + 1 + p))


def first_looks(pl: Play, product: Product) -> dict[str, tuple[Array, tuple[float, float]]]:
    """Return how the parts list draws each part: turned and seen as the first step that shows it
    draws it (so that a template cut from the list looks like the part in the steps), unless the
    product gives the part a ``view`` of its own (then upright, from that view)."""
    out: dict[str, tuple[Array, tuple[float, float]]] = {}
    for sc in pl.steps:
        for s in sc.shown:
            if s.type not in out:
                out[s.type] = (s.pose[:3, :3], sc.view)
    for name, spec in product.parts.items():
        if spec.view is not None or name not in out:
            out[name] = (np.eye(3), spec.view or PARTS_VIEW)
    return out


def part_drawing(pl: Play, part: str, scale: float, k: float,
                 look: tuple[Array, tuple[float, float]]) -> tuple[Image.Image, Box]:
    """Draw one part alone at ``scale``, turned by ``look``'s rotation and seen from its view; return
    the image and the part's box in it."""
    return mesh_drawing(pl.meshes[(part, False)], scale, k, look)


def mesh_drawing(mesh: Mesh, scale: float, k: float,
                 look: tuple[Array, tuple[float, float]]) -> tuple[Image.Image, Box]:
    """Draw ``mesh`` alone at ``scale`` (pixels per millimetre), turned and seen as ``look`` says; return the
    image and the drawing's box in it."""
    turn, view = look
    m = np.eye(4)
    m[:3, :3] = turn
    mesh = mesh.transformed(m)
    cam = Camera(*view)
    probe = cam.at_scale(scale, mesh.vertices, (0.0, 0.0)).project(mesh.vertices)
    pad = 6 * k
    w = int(np.ceil(probe[:, 0].max() - probe[:, 0].min() + 2 * pad))
    h = int(np.ceil(probe[:, 1].max() - probe[:, 1].min() + 2 * pad))
    cam = cam.at_scale(scale, mesh.vertices, (w / 2, h / 2))
    raster = render([Solid(mesh, 0)], cam, (w, h), ss=SS, thick=2.0 * k, thin=1.1 * k)
    found = visible_boxes(raster, 2.0 * k).get(0)
    return to_image(raster.grey, SS), found[0] if found else (0.0, 0.0, float(w), float(h))


def _parts_page(pl: Play, product: Product, page: tuple[int, int], scales: dict[str, float],
                dpi: int) -> tuple[Image.Image, Placed, dict[str, Box]]:
    """Return the parts-list page, its placed image, and each part's box on the page."""
    k = dpi / 150
    pw, ph = page
    mx, my = round(0.07 * pw), round(0.06 * ph)
    inner = (mx + 24 * k, my + 70 * k, pw - mx - 24 * k, ph - my - 24 * k)
    gap, label = 44 * k, 34 * k
    names = [p.name for p in pl.catalog.parts]
    looks = first_looks(pl, product)
    fit = 1.0
    for _ in range(8):
        drawings = {n: part_drawing(pl, n, scales[n] * fit, k, looks[n]) for n in names}
        rows: list[list[str]] = [[]]
        x = inner[0]
        for n in names:
            wd = drawings[n][0].width
            if rows[-1] and x + wd > inner[2]:
                rows.append([])
                x = inner[0]
            rows[-1].append(n)
            x += wd + gap
        heights = [max(drawings[n][0].height for n in r) + label for r in rows]
        widest = max(drawings[n][0].width for n in names)
        if sum(heights) + gap * (len(rows) - 1) <= inner[3] - inner[1] and widest <= inner[2] - inner[0]:
            break
        fit *= 0.85
    img = Image.new("L", page, 255)
    draw = ImageDraw.Draw(img)
    draw.rounded_rectangle([mx, my, pw - mx, ph - my], radius=round(14 * k), outline=0, width=max(1, round(2 * k)))
    f = overlay.font(round(30 * k))
    draw.text((mx + 24 * k, my + 22 * k), product.name.replace("-", " ").upper(), fill=0, font=f)
    boxes: dict[str, Box] = {}
    # Rows a little apart, the block of them centred on the page.
    spare = max(0.0, inner[3] - inner[1] - sum(heights))
    slack = min(spare / (len(rows) + 1), 70 * k)
    y = inner[1] + (spare - slack * (len(rows) - 1)) / 2
    for r, rh in zip(rows, heights, strict=True):
        total = sum(drawings[n][0].width for n in r) + gap * (len(r) - 1)
        x = inner[0] + (inner[2] - inner[0] - total) / 2
        for n in r:
            sub, pbox = drawings[n]
            oy = y + (rh - label - sub.height) / 2
            img.paste(sub, (round(x), round(oy)))
            boxes[n] = (round(x) + pbox[0], round(oy) + pbox[1], round(x) + pbox[2], round(oy) + pbox[3])
            tf = overlay.font(round(24 * k))
            draw.text((boxes[n][0], boxes[n][3] + 8 * k), f"{pl.catalog[n].count}x", fill=0, font=tf,
                      stroke_width=max(1, round(k)), stroke_fill=0)
            x += sub.width + gap
        y += rh + slack
    region = (mx, my, pw - mx + 1, ph - my + 1)
    objs = tuple(Obj(n, (b[0] - region[0], b[1] - region[1], b[2] - region[0], b[3] - region[1]), True)
                 for n, b in boxes.items())
    return img, Placed(1, region, "parts", objs), boxes


def synthesize(product: Product, *, seed: int = 0, dpi: int = 150) -> SynthManual:
    """Return the manual of ``product`` drawn at ``dpi``; ``seed`` picks the views, scales and layout
    jitter (the same seed gives the same manual). Raises :class:`~atsg.errors.ProductError` for steps
    that cannot be assembled as written."""
    pl = play(product)
    rng = random.Random(seed)
    k = dpi / 150
    page = (round(A4[0] * dpi), round(A4[1] * dpi))
    pw, ph = page
    mx, my, gutter = round(0.06 * pw), round(0.05 * ph), round(0.045 * ph)
    per = product.steps_per_page
    cell = (pw - 2 * mx, (ph - 2 * my - gutter * (per - 1)) // per)

    drawn: list[Drawn] = [draw_step(pl, sc, cell, rng, dpi) for sc in pl.steps]
    seen: dict[str, list[float]] = {}
    for sc, d in zip(pl.steps, drawn, strict=True):
        for s in sc.shown:
            seen.setdefault(s.type, []).append(d.scale)
    scales = {n: statistics.median(v) for n, v in seen.items()}

    parts_img, parts_placed, boxes = _parts_page(pl, product, page, scales, dpi)
    pages: list[Image.Image] = [parts_img]
    placed: list[Placed] = [parts_placed]
    for i, d in enumerate(drawn):
        slot = i % per
        if slot == 0:
            pages.append(Image.new("L", page, 255))
        pg = pages[-1]
        x0, y0 = mx, my + slot * (cell[1] + gutter)
        pg.paste(d.image, (x0, y0))
        ink = ink_box(d.image, 6 * k)
        region = (x0 + ink[0], y0 + ink[1], x0 + ink[2], y0 + ink[3])
        objs = tuple(Obj(o.label, (o.box[0] - ink[0], o.box[1] - ink[1], o.box[2] - ink[0], o.box[3] - ink[1]),
                         o.visible, o.inset, o.mounted) for o in d.objects)
        placed.append(Placed(len(pages), region, "step", tuple(clip(o, region) for o in objs), pl.steps[i].repeat))
    for n, pg in enumerate(pages):
        ImageDraw.Draw(pg).text((pw / 2, ph - my / 2), str(n + 1), fill=0, font=overlay.font(round(18 * k)),
                                anchor="mm")
    units = tuple((sc.number, motion, main, part) for sc in pl.steps for motion, main, part in sc.units)
    return SynthManual(product.name, dpi, seed, tuple(pages), tuple(placed), units, pl.catalog,
                       {n: (1, b) for n, b in boxes.items()})


def clip(o: Obj, region: tuple[int, int, int, int]) -> Obj:
    w, h = region[2] - region[0], region[3] - region[1]
    b = (min(max(0.0, o.box[0]), w), min(max(0.0, o.box[1]), h), min(max(0.0, o.box[2]), w),
         min(max(0.0, o.box[3]), h))
    return Obj(o.label, tuple(round(v, 1) for v in b), o.visible, o.inset, o.mounted)  # type: ignore[arg-type]
