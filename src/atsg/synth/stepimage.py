"""One instruction image: a step's scene drawn as line art, with its marks and its ground truth.

:func:`draw_step` renders the parts of a :class:`~atsg.synth.scene.StepScene` from the step's view
(jittered by the caller's random source, so scales and angles differ from step to step), draws the
arrows from loose parts to where they go, dashed paths for fasteners, turn arrows for tightening, the
step number and an inset detail box that repeats a part; and reads back from the renderer which part
instances show and where (:class:`Obj`).
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from . import overlay
from .camera import Camera
from .draw import NOTHING, TOOL, Raster, Solid, render, to_image, visible_boxes
from .geometry import Array, apply
from .scene import Play, StepScene
from .shapes import allen_key

Box = tuple[float, float, float, float]
SS = 2  # supersampling of the renderer
SHOWS = 0.35  # a part counts as visible when at least this share of it shows


@dataclass(frozen=True, slots=True)
class Obj:
    """A drawn part: ``box`` in the image's pixels; ``visible`` when a detector should report it (enough
    of it shows, and it is not an inserted fastener, of which only the head shows); ``inset`` when it
    is the repeat inside a detail box; ``mounted`` when an assembly holds it."""

    label: str
    box: Box
    visible: bool
    inset: bool = False
    mounted: bool = False


@dataclass(frozen=True, slots=True, eq=False)
class Drawn:
    """One drawn image before it is placed on a page; ``scale`` is its camera's pixels per millimetre."""

    image: Image.Image
    objects: tuple[Obj, ...]
    scale: float


def _frame_on(axis: Array, toward: Array | None = None) -> Array:
    """Return a 4x4 rotation whose z axis is ``axis`` and whose x axis leans towards ``toward``."""
    z = axis / (np.linalg.norm(axis) or 1.0)
    x = np.cross([0.0, 0.0, 1.0], z) if abs(z[2]) < 0.9 else np.cross([0.0, 1.0, 0.0], z)
    if toward is not None:
        lean = toward - np.dot(toward, z) * z
        if np.linalg.norm(lean) > 1e-6:
            x = lean
    x = x / np.linalg.norm(x)
    m = np.eye(4)
    m[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    return m


def _solids(play: Play, sc: StepScene, up: Array) -> list[Solid]:
    """Return the step's part meshes in its world, and the hex key of a tightening step (its long arm
    leaning towards the paper's ``up``, so that it reads)."""
    solids = []
    for s in sc.shown:
        inserted = s.mounted and play.catalog[s.type].is_fastener
        solids.append(Solid(play.meshes[(s.type, inserted)].transformed(s.pose), s.instance))
    if sc.turns:
        t = sc.turns[0]
        m = _frame_on(t.axis, up)
        m[:3, 3] = t.point + t.axis * 4.0
        solids.append(Solid(allen_key(8.0, 130.0, 40.0).transformed(m), TOOL))
    return solids


def _ink(grey: NDArray[np.uint8], ss: int) -> Box:
    """Return the box (output pixels) of what is drawn on the ``ss``-times canvas ``grey``."""
    dark = grey < 128
    rows, cols = np.nonzero(dark.any(axis=1))[0], np.nonzero(dark.any(axis=0))[0]
    if not len(rows):
        return (0.0, 0.0, grey.shape[1] / ss, grey.shape[0] / ss)
    return (cols[0] / ss, rows[0] / ss, (cols[-1] + 1) / ss, (rows[-1] + 1) / ss)


def _box_of(points: Array) -> Box:
    return (float(points[:, 0].min()), float(points[:, 1].min()), float(points[:, 0].max()), float(points[:, 1].max()))


def _exit(c: tuple[float, float], d: tuple[float, float], box: Box) -> float:
    """Return the length along unit direction ``d`` from ``c`` (inside ``box``) to the box's edge."""
    hw, hh = (box[2] - box[0]) / 2, (box[3] - box[1]) / 2
    tx = hw / abs(d[0]) if abs(d[0]) > 1e-9 else math.inf
    ty = hh / abs(d[1]) if abs(d[1]) > 1e-9 else math.inf
    return min(tx, ty)


def _body_arrow(draw: ImageDraw.ImageDraw, cam: Camera, pts: Array, delta: Array, k: float) -> None:
    """Draw the arrow of a body part (or assembly) moving by ``delta`` (world) from where ``pts`` lie."""
    loose = _box_of(cam.project(pts))
    c0 = ((loose[0] + loose[2]) / 2, (loose[1] + loose[3]) / 2)
    # Projection is affine: the whole box moves on paper by the projection of ``delta``.
    (ox, oy), (dx, dy) = cam.point(np.zeros(3)), cam.point(delta)
    c1 = (c0[0] + dx - ox, c0[1] + dy - oy)
    dist = math.dist(c0, c1)
    if dist < 1e-6:
        return
    d = ((c1[0] - c0[0]) / dist, (c1[1] - c0[1]) / dist)
    gap = 8 * k
    a = _exit(c0, d, loose) + gap
    b = dist - _exit(c0, d, loose) - gap
    if b - a < 36 * k:  # the part and its place overlap on paper: put the arrow beside the part
        side = (-d[1], d[0])
        off = _exit(c0, side, loose) + 14 * k
        s0 = (c0[0] + side[0] * off, c0[1] + side[1] * off)
        length = max(40 * k, min(dist, 70 * k))
        overlay.arrow(draw, s0, (s0[0] + d[0] * length, s0[1] + d[1] * length), SS, width=2.6 * k, head=14 * k)
        return
    overlay.arrow(draw, (c0[0] + d[0] * a, c0[1] + d[1] * a), (c0[0] + d[0] * b, c0[1] + d[1] * b), SS,
                  width=2.6 * k, head=14 * k)


def _turn_arrow(draw: ImageDraw.ImageDraw, cam: Camera, point: Array, axis: Array, k: float) -> None:
    m = _frame_on(axis)
    r = 22 * k / cam.scale
    ring = [apply(m, (r * math.cos(math.radians(a)), r * math.sin(math.radians(a)), 0.0)) + point + axis * 6.0
            for a in range(-60, 240, 15)]
    overlay.polyline_arrow(draw, [cam.point(p) for p in ring], SS, width=2.0 * k, head=11 * k, halo=1.5 * k)


def _inset(play: Play, sc: StepScene, draw: ImageDraw.ImageDraw, canvas: Image.Image, raster: Raster, cam: Camera,
           frame: tuple[float, float, float], k: float) -> Obj:
    """Draw the step's inset: a framed box in the right-hand column (``frame`` = its left edge, width and
    the canvas's bottom margin) repeating a part at a larger scale with its count, and a circle with a
    leader on the spot it details. The box hides what it covers in ``raster``; returns the repeat."""
    assert sc.inset is not None
    part, spot = sc.inset
    x0, iw, bottom = frame
    h = canvas.height / SS
    ih = min(0.5 * h, iw * 1.15)
    sx, sy = cam.point(spot)
    cy = min(max(sy, 12 * k + ih / 2), h - bottom - ih / 2)
    box = (x0, cy - ih / 2, x0 + iw, cy + ih / 2)
    raster.ids[round(box[1] * SS):round(box[3] * SS), round(box[0] * SS):round(box[2] * SS)] = NOTHING
    overlay.circle(draw, (sx, sy), 20 * k, SS, width=1.6 * k)
    d = math.dist((sx, sy), (box[0], cy)) or 1.0
    overlay.line(draw, (sx + (box[0] - sx) / d * 20 * k, sy + (cy - sy) / d * 20 * k), (box[0], cy), SS,
                 width=1.4 * k)
    overlay.frame(draw, box, SS, width=2.0 * k, radius=10 * k)

    mesh = play.meshes[(part, False)]
    w, hh = round(box[2] - box[0]), round(box[3] - box[1])
    pad = 14 * k
    sub = render([Solid(mesh, 0)], Camera(cam.azimuth, cam.elevation).fitted(
        mesh.vertices, (pad, pad, w - pad, hh - pad - 26 * k), 0.9), (w, hh), ss=SS, thick=2.2 * k, thin=1.2 * k)
    found = visible_boxes(sub, 2.0 * k).get(0)
    pbox = found[0] if found else (0.0, 0.0, float(w), float(hh))
    edge = round(2.5 * k * SS)  # keep the frame's own line
    canvas.paste(Image.fromarray(sub.grey[edge:-edge, edge:-edge]), (round(box[0] * SS) + edge,
                                                                      round(box[1] * SS) + edge))
    loose = {i for mv in sc.moves for i in mv.instances}
    n = sum(1 for s in sc.shown if s.type == part and s.instance in loose) or \
        sum(1 for s in sc.shown if s.type == part)
    overlay.text(draw, (box[0] + 12 * k, box[3] - 10 * k), f"{n}x", SS, size=22 * k, bold=True, anchor="lb")
    return Obj(part, (pbox[0] + box[0], pbox[1] + box[1], pbox[2] + box[0], pbox[3] + box[1]), True, inset=True)


def _moves(draw: ImageDraw.ImageDraw, sc: StepScene, cam: Camera, by_id: dict[int, Solid], shows: set[int],
           k: float) -> None:
    """Draw how the loose parts go in: dashed paths for fasteners, arrows for body parts and assemblies,
    and turn arrows on the fasteners to tighten. A part that does not show gets no mark."""
    for mv in sc.moves:
        if mv.fastener:
            for i, (a, b) in zip(mv.instances, mv.paths, strict=True):
                if i in shows:
                    overlay.dashed(draw, cam.point(a), cam.point(b), SS, width=1.3 * k, dash=6 * k, gap=4 * k)
        elif len(mv.paths) == 1:  # an assembly (or one part) moves as a whole
            if any(i in shows for i in mv.instances):
                a, b = mv.paths[0]
                _body_arrow(draw, cam, np.concatenate([by_id[i].mesh.vertices for i in mv.instances]), b - a, k)
        else:
            for i, (a, b) in zip(mv.instances, mv.paths, strict=True):
                if i in shows:
                    _body_arrow(draw, cam, by_id[i].mesh.vertices, b - a, k)
    for t in sc.turns:
        _turn_arrow(draw, cam, t.point, t.axis, k)


def draw_step(play: Play, sc: StepScene, size: tuple[int, int], rng: random.Random, dpi: int, *,
              number: bool = True) -> Drawn:
    """Return step ``sc`` drawn on a ``size`` (w, h) canvas at ``dpi``, with the parts it shows; without
    its step number when not ``number`` (a layout that prints the number itself)."""
    k = dpi / 150
    w, h = size
    m = 16 * k
    top = 12 * k
    left = m + (64 * k if number else 0.0)  # the step number's column
    inset_w = 0.24 * w if sc.inset else 0.0
    az = sc.view[0] + rng.uniform(-sc.jitter[0], sc.jitter[0])
    el = min(85.0, max(-85.0, sc.view[1] + rng.uniform(-sc.jitter[1], sc.jitter[1])))
    solids = _solids(play, sc, Camera(az, el).axes()[1])
    kinds = {s.instance: s.type for s in sc.shown}
    framed = [s for s in solids if not sc.focus or kinds.get(s.instance) in sc.focus]
    pts = np.concatenate([s.mesh.vertices for s in framed])
    area = (left, top, w - m - inset_w - (16 * k if inset_w else 0), h - m)
    fill = rng.uniform(0.78, 0.94) if not sc.focus else rng.uniform(0.95, 1.05)
    cam = Camera(az, el).fitted(pts, area, fill)
    raster = render(solids, cam, size, ss=SS, thick=2.0 * k, thin=1.1 * k)
    if sc.focus:  # a close-up: what falls outside the focus's frame is cut off at the frame
        fx1, fy1, fx2, fy2 = (round(v * SS) for v in area)
        keep = np.zeros(raster.grey.shape, dtype=bool)
        keep[fy1:fy2, fx1:fx2] = True
        raster.grey[~keep] = 255
        raster.ids[~keep] = NOTHING
    canvas = Image.fromarray(raster.grey)
    draw = ImageDraw.Draw(canvas)
    if sc.focus:
        overlay.frame(draw, area, SS, width=2.0 * k, radius=14 * k, fill=False)

    by_id = {s.instance: s for s in solids}
    # What shows is known before the marks go on: a part hidden behind another gets no arrow.
    seen = visible_boxes(raster, 2.0 * k)
    _moves(draw, sc, cam, by_id, {i for i, (_, px) in seen.items() if px >= SHOWS * raster.own.get(i, 0) > 0}, k)
    # The number and the turn arrow sit against the drawing, so that only white gutters part the steps.
    ink = area if sc.focus else _ink(raster.grey, SS)
    if sc.turn_over:
        overlay.turn_over(draw, (min(ink[2] + 40 * k, area[2] - 50 * k), ink[1] + 30 * k), 46 * k, SS)
    if number:
        overlay.text(draw, (max(m, ink[0] - 60 * k), ink[1]), str(sc.number), SS, size=40 * k, bold=True)
    insets = [_inset(play, sc, draw, canvas, raster, cam, (w - m - inset_w, inset_w, m), k)] if sc.inset else []

    seen = visible_boxes(raster, 2.0 * k)  # again: the inset covers part of the drawing
    parts: list[Obj] = []
    for s in sc.shown:
        fastener = play.catalog[s.type].is_fastener
        own = raster.own.get(s.instance, 0)
        if s.instance in seen:
            box, shown_px = seen[s.instance]
            enough = own > 0 and shown_px / own >= SHOWS
        else:
            box = _box_of(cam.project(by_id[s.instance].mesh.vertices))
            box = (max(0.0, box[0]), max(0.0, box[1]), min(float(w), box[2]), min(float(h), box[3]))
            enough = False
        parts.append(Obj(s.type, box, enough and not (fastener and s.mounted), mounted=s.mounted))
    return Drawn(to_image(np.asarray(canvas), SS), (*parts, *insets), cam.scale)
