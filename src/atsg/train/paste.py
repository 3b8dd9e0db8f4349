"""Copy-paste synthesis, for a product known only by its catalog's templates (a user's real manual).

Each image is a white sheet with template crops pasted at random scale, in-plane rotation and flips,
each opaque within its own outline, so that a later part hides what lies under it; among clutter of
the kinds manuals are full of: arrows, dashed insertion paths, bold step numbers, "2x" counts, framed
boxes. A pasted part is labelled with the box of what still shows of it, and only while at least
:data:`SHOWS` of its ink shows (as the generated manuals' truth decides what a detector should see).
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping, Sequence

import cv2
import numpy as np

from .samples import Grey, Sample

SHOWS = 0.35
INK = 160  # darker than this is a line
SHEET = ((720, 1200), (480, 860))  # widths, heights of the sheets drawn


def outline_mask(template: Grey) -> Grey:
    """Return the mask (255 inside) of a template's part: everything not reached from the crop's border
    through white, so that the white faces of a drawing hide what lies behind it."""
    ink = cv2.dilate((template < INK).astype(np.uint8), np.ones((3, 3), np.uint8))
    outside = (1 - ink).astype(np.uint8) * 255
    padded = np.pad(outside, 1, constant_values=255)
    h, w = padded.shape
    cv2.floodFill(padded, np.zeros((h + 2, w + 2), np.uint8), (0, 0), 128)
    return np.where(padded[1:-1, 1:-1] == 128, 0, 255).astype(np.uint8)


def _pose(template: Grey, rng: random.Random, scale: float) -> tuple[Grey, Grey]:
    """Return the template (and its outline mask) scaled, flipped and turned in the plane at random."""
    img, mask = template, outline_mask(template)
    if rng.random() < 0.5:
        img, mask = img[:, ::-1], mask[:, ::-1]
    if rng.random() < 0.2:
        img, mask = img[::-1], mask[::-1]
    h, w = img.shape
    angle = rng.choice([0.0, 90.0, 180.0, 270.0]) if rng.random() < 0.3 else rng.uniform(-35, 35)
    rad = math.radians(angle)
    nw = int(abs(w * math.cos(rad)) + abs(h * math.sin(rad))) + 2
    nh = int(abs(w * math.sin(rad)) + abs(h * math.cos(rad))) + 2
    m = cv2.getRotationMatrix2D((w / 2, h / 2), angle, scale)
    m[0, 2] += (nw * scale - w) / 2
    m[1, 2] += (nh * scale - h) / 2
    size = (max(1, round(nw * scale)), max(1, round(nh * scale)))
    turned = cv2.warpAffine(np.ascontiguousarray(img), m, size, flags=cv2.INTER_AREA, borderValue=255)
    outline = cv2.warpAffine(np.ascontiguousarray(mask), m, size, flags=cv2.INTER_NEAREST, borderValue=0)
    return np.asarray(turned, np.uint8), np.asarray(outline, np.uint8)


def _clutter(sheet: Grey, rng: random.Random) -> None:
    """Draw the marks manuals put beside parts: arrows, dashes, step numbers, counts, frames."""
    h, w = sheet.shape
    for _ in range(rng.randint(1, 6)):
        kind = rng.random()
        x, y = rng.uniform(0, w), rng.uniform(0, h)
        if kind < 0.3:
            a = rng.uniform(0, 2 * math.pi)
            length = rng.uniform(40, 160)
            end = (round(x + length * math.cos(a)), round(y + length * math.sin(a)))
            cv2.arrowedLine(sheet, (round(x), round(y)), end, 0, rng.choice([2, 3]), cv2.LINE_AA, tipLength=0.18)
        elif kind < 0.5:
            a = rng.uniform(0, 2 * math.pi)
            for k in range(rng.randint(4, 12)):
                p0 = (round(x + 10 * k * math.cos(a)), round(y + 10 * k * math.sin(a)))
                p1 = (round(x + (10 * k + 6) * math.cos(a)), round(y + (10 * k + 6) * math.sin(a)))
                cv2.line(sheet, p0, p1, 0, 1, cv2.LINE_AA)
        elif kind < 0.7:
            text = str(rng.randint(1, 12)) if rng.random() < 0.6 else f"{rng.randint(2, 8)}x"
            cv2.putText(sheet, text, (round(x), round(y)), cv2.FONT_HERSHEY_SIMPLEX, rng.uniform(0.8, 1.8), 0,
                        rng.randint(2, 4), cv2.LINE_AA)
        elif kind < 0.85:
            bw, bh = rng.uniform(80, 260), rng.uniform(80, 260)
            cv2.rectangle(sheet, (round(x), round(y)), (round(x + bw), round(y + bh)), 0, 2, cv2.LINE_AA)
        else:
            cv2.circle(sheet, (round(x), round(y)), round(rng.uniform(12, 30)), 0, 2, cv2.LINE_AA)


def paste_sample(templates: Mapping[int, Sequence[Grey]], rng: random.Random, scale: tuple[float, float] = (0.7, 1.3),
                 parts: tuple[int, int] = (1, 9)) -> Sample:
    """Return one sheet of pasted templates (``templates`` by class index) among clutter."""
    w = rng.randint(*SHEET[0])
    h = rng.randint(*SHEET[1])
    sheet = np.full((h, w), 255, np.uint8)
    _clutter(sheet, rng)
    owner = np.full((h, w), -1, np.int32)  # which pasted part each ink pixel belongs to
    classes = sorted(templates)
    placed: list[tuple[int, int]] = []  # (class, ink pixels of its own when pasted)
    for _ in range(rng.randint(*parts)):
        cls = rng.choice(classes)
        img, mask = _pose(rng.choice(list(templates[cls])), rng, rng.uniform(*scale))
        ph, pw = img.shape
        if pw >= w or ph >= h:
            continue
        x0, y0 = rng.randint(0, w - pw), rng.randint(0, h - ph)
        inside = mask > 0
        region = sheet[y0:y0 + ph, x0:x0 + pw]
        region[inside] = img[inside]
        owned = owner[y0:y0 + ph, x0:x0 + pw]
        owned[inside] = -1
        owned[inside & (img < INK)] = len(placed)
        placed.append((cls, int((inside & (img < INK)).sum())))
    objects = []
    for k, (cls, ink) in enumerate(placed):
        ys, xs = np.nonzero(owner == k)
        if ink == 0 or len(xs) < SHOWS * ink:
            continue
        objects.append((cls, (float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1))))
    return Sample(sheet, tuple(objects))


def paste_samples(templates: Mapping[int, Sequence[Grey]], count: int, seed: int) -> list[Sample]:
    """Return ``count`` pasted sheets, the same for the same ``seed``."""
    rng = random.Random(seed)
    return [paste_sample(templates, rng) for _ in range(count)]
