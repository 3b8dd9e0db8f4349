"""From a labelled image to what the network is trained on, in plain numpy.

:func:`fit` places an image in the network's input as :func:`atsg.detect.yolo.letterbox` does at run
time (scaled to fit, on the same grey padding), at a random scale and offset, so that training sees
what inference will. :func:`targets` makes the CenterNet-style targets on the output grid (one cell
per ``stride`` pixels): per class a Gaussian peak at each object's centre (1 at its cell), and at the
cells near the centre the object's distances to its four sides (log, in strides) with their weight.
"""

from __future__ import annotations

import random

import cv2
import numpy as np
import numpy.typing as npt

from ..detect.yolo import PAD
from .samples import Box, Sample

Floats = npt.NDArray[np.float32]
MIN_SIDE = 2.0  # pixels: smaller objects (after scaling) are not trained on


def fit(sample: Sample, size: tuple[int, int], rng: random.Random | None) -> tuple[Floats, list[tuple[int, Box]]]:
    """Return the ``1 x H x W`` input (0..1) of ``sample`` fitted into ``size`` = (W, H), and its objects'
    boxes in input pixels. Without ``rng`` it is centred at the fitting scale (as at run time); with it,
    the scale varies by -30%..+10% (cropping what falls outside) and the offset is random."""
    h, w = sample.pixels.shape
    tw, th = size
    r = min(tw / w, th / h)
    if rng is not None:
        r *= rng.uniform(0.7, 1.1)
    nw, nh = max(1, round(w * r)), max(1, round(h * r))
    resized = cv2.resize(sample.pixels, (nw, nh), interpolation=cv2.INTER_AREA if r < 1 else cv2.INTER_LINEAR)
    if rng is None:
        ox, oy = round((tw - nw) / 2 - 0.1), round((th - nh) / 2 - 0.1)
    else:
        ox = rng.randint(min(0, tw - nw), max(0, tw - nw))
        oy = rng.randint(min(0, th - nh), max(0, th - nh))
    canvas = np.full((th, tw), PAD, np.uint8)
    sx0, sy0 = max(0, -ox), max(0, -oy)
    dx0, dy0 = max(0, ox), max(0, oy)
    cw, ch = min(nw - sx0, tw - dx0), min(nh - sy0, th - dy0)
    canvas[dy0:dy0 + ch, dx0:dx0 + cw] = resized[sy0:sy0 + ch, sx0:sx0 + cw]
    objects = []
    for cls, (x1, y1, x2, y2) in sample.objects:
        b = (x1 * r + ox, y1 * r + oy, x2 * r + ox, y2 * r + oy)
        c = (max(b[0], dx0), max(b[1], dy0), min(b[2], dx0 + cw), min(b[3], dy0 + ch))
        area = (b[2] - b[0]) * (b[3] - b[1])
        # A part mostly cut off by the crop is no longer one to find.
        if c[2] - c[0] >= MIN_SIDE and c[3] - c[1] >= MIN_SIDE and (c[2] - c[0]) * (c[3] - c[1]) >= 0.6 * area:
            objects.append((cls, c))
    return (canvas.astype(np.float32) / 255.0)[None], objects


def targets(objects: list[tuple[int, Box]], classes: int, grid: tuple[int, int],
            stride: int) -> tuple[Floats, Floats, Floats]:
    """Return (heat ``classes x gh x gw``, sides ``4 x gh x gw``, weight ``gh x gw``) for ``objects``
    (boxes in input pixels) on a ``grid`` = (gw, gh) of cells ``stride`` pixels wide."""
    gw, gh = grid
    heat = np.zeros((classes, gh, gw), np.float32)
    sides = np.zeros((4, gh, gw), np.float32)
    weight = np.zeros((gh, gw), np.float32)
    ys, xs = np.mgrid[0:gh, 0:gw].astype(np.float32)
    cx_cells, cy_cells = (xs + 0.5) * stride, (ys + 0.5) * stride
    # Larger objects first, so that a small one's sides win the cells the two share.
    for cls, (x1, y1, x2, y2) in sorted(objects, key=lambda o: -(o[1][2] - o[1][0]) * (o[1][3] - o[1][1])):
        cx, cy = (x1 + x2) / 2 / stride, (y1 + y2) / 2 / stride
        sx = max(0.6, (x2 - x1) / stride / 6)
        sy = max(0.6, (y2 - y1) / stride / 6)
        g = np.exp(-(((xs + 0.5 - cx) / sx) ** 2 + ((ys + 0.5 - cy) / sy) ** 2) / 2).astype(np.float32)
        ci, cj = min(gh - 1, max(0, int(cy))), min(gw - 1, max(0, int(cx)))
        g[ci, cj] = 1.0
        np.maximum(heat[cls], g, out=heat[cls])
        near = (g > 0.3) & (cx_cells > x1) & (cx_cells < x2) & (cy_cells > y1) & (cy_cells < y2)
        near[ci, cj] = True
        d = np.stack([cx_cells - x1, cy_cells - y1, x2 - cx_cells, y2 - cy_cells])
        d = np.log(np.maximum(d, 0.5) / stride)
        sides[:, near] = d[:, near]
        weight[near] = g[near]
    return heat, sides, weight
