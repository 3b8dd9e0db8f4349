"""Chamfer matching of line-art templates: where, at which scale and in which of eight poses (four
right-angle rotations, each optionally mirrored) a part's drawing appears in an instruction image.

Raw-pixel correlation fails on line art: a drawing is a few thin lines, and a one-pixel shift of a
line makes it miss entirely. Both the image and the template are therefore compared through their
*distance transforms*. Every template line pixel is scored ``g(d) = max(0, 1 - d / tolerance)`` by
the distance ``d`` to the nearest drawn pixel of the image (**coverage**: how much of the template
is there); every drawn image pixel inside the template's silhouette is scored by its distance to the
nearest template line (**precision**: how much of what is drawn there the template explains). The
score is their harmonic mean, so a part drawn inside clutter (high coverage, low precision) and a
fragment of a part (high precision, low coverage) both score low.

Comparing through line *directions* as well (four bins of 45 degrees) keeps a screw's shaft from
matching any straight edge. This module prepares templates, their poses and the distance maps;
:mod:`atsg.detect.search` runs the coarse-to-fine search, where a larger pooling factor for larger
templates widens the tolerance in step with the error a coarse scale (every other one of a ladder of
about 5% steps) makes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import cv2
import numpy as np
import numpy.typing as npt

from ..errors import DetectorError
from .config import REFERENCE_DPI, ChamferConfig, ipx, px

if TYPE_CHECKING:
    from .oriented import OrientedLines, OrientedRing

Floats = npt.NDArray[np.float32]
Mask = npt.NDArray[np.bool_]

_TEMPLATE_PAD = 2  # white pixels around a template's crop, so that its outline's blur stays on it
PoseCache = dict[tuple[int, int, tuple[int, bool], float], "Pose | None"]  # (scale index, pooling, pose, dpi)


def ink_of(grey: npt.NDArray[np.uint8], level: int) -> Mask:
    """Return where ``grey`` is drawn."""
    return np.asarray(grey < level, dtype=np.bool_)


def tolerance_for(shape: tuple[int, int], config: ChamferConfig, dpi: float) -> float:
    """Return the tolerance (full-resolution pixels at ``dpi``) for a pose of ``shape``: the config's share
    of its size, rounded down to one of its tolerance levels."""
    levels = [px(mm, dpi) for mm in config.tolerances_mm]
    want = config.tolerance * float(np.sqrt(shape[0] * shape[1]))
    return max([levels[0], *(v for v in levels if v <= want)])


def distance(ink: Mask) -> Floats | None:
    """Return every pixel's distance to the nearest drawn pixel of ``ink``; None when nothing is drawn."""
    if not ink.any():
        return None
    return np.asarray(cv2.distanceTransform((~ink).astype(np.uint8), cv2.DIST_L2, 3), dtype=np.float32)


def closeness_of(d: Floats | None, shape: tuple[int, ...], tolerance: float) -> Floats:
    """Return ``g(d)`` from a distance map made by :func:`distance` (None: nothing drawn, all zero)."""
    if d is None:
        return np.zeros(shape, np.float32)
    return np.asarray(np.clip(1.0 - d / tolerance, 0.0, 1.0), dtype=np.float32)


def closeness(ink: Mask, tolerance: float) -> Floats:
    """Return ``g(d)`` for every pixel: 1 on a drawn pixel, falling linearly to 0 at ``tolerance``."""
    return closeness_of(distance(ink), ink.shape, tolerance)


def pool(ink: Mask, f: int) -> Mask:
    """Return ``ink`` max-pooled by ``f`` (a coarse pixel is drawn when any of its pixels is)."""
    if f == 1:
        return ink
    h, w = ink.shape
    hp, wp = -(-h // f) * f, -(-w // f) * f
    padded = np.zeros((hp, wp), np.bool_)
    padded[:h, :w] = ink
    return np.asarray(padded.reshape(hp // f, f, wp // f, f).any(axis=(1, 3)), dtype=np.bool_)


def silhouette(ink: Mask) -> Mask:
    """Return the part's filled outline: its lines and every white area they enclose."""
    closed = cv2.dilate(ink.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    _, labels = cv2.connectedComponents((~closed).astype(np.uint8), connectivity=4)
    border = np.unique(np.concatenate((labels[0], labels[-1], labels[:, 0], labels[:, -1])))
    outside = np.isin(labels, border) & ~closed
    return np.asarray(~outside, dtype=np.bool_)


def main_drawing(ink: Mask, gap: int) -> Mask:
    """Return ``ink`` without the separate marks beside the part (a count such as "8x", a caption):
    the largest blob (its pieces joined across ``gap`` pixels) and whatever touches its bounding box are kept."""
    blobs = cv2.dilate(ink.astype(np.uint8), np.ones((2 * gap + 1, 2 * gap + 1), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(blobs, connectivity=8)
    if n <= 2:
        return ink
    big = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    x, y, w, h = (int(v) for v in stats[big, :4])
    keep = np.zeros(n, np.bool_)
    for i in range(1, n):
        xi, yi, wi, hi = (int(v) for v in stats[i, :4])
        keep[i] = xi < x + w and x < xi + wi and yi < y + h and y < yi + hi
    return np.asarray(ink & keep[labels], dtype=np.bool_)


@dataclass(frozen=True, slots=True, eq=False)
class Template:
    """One prepared template: the grey crop tight around the part's drawing (white-padded), drawn at ``dpi``."""

    label: str
    grey: npt.NDArray[np.uint8]
    dpi: float = REFERENCE_DPI

    @staticmethod
    def prepare(label: str, grey: npt.NDArray[np.uint8], config: ChamferConfig,
                dpi: float = REFERENCE_DPI) -> Template:
        """Return the template of ``grey`` (drawn at ``dpi``); raise :class:`DetectorError` when nothing
        is drawn on it."""
        drawn = ink_of(grey, config.ink)
        if not drawn.any():
            raise DetectorError("the template is empty: nothing is drawn on it")
        drawn = main_drawing(drawn, ipx(config.caption_gap_mm, dpi))
        rows, cols = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
        crop = np.where(drawn, grey, 255).astype(np.uint8)[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
        return Template(label, np.pad(crop, _TEMPLATE_PAD, constant_values=255), dpi)


@dataclass(frozen=True, slots=True, eq=False)
class Pose:
    """A template at one scale and pose: its line pixels weighted ``1 / n`` (so that a correlation
    gives the mean closeness, the coverage), their count ``n``, and, made when first rescored, the
    oriented split (:mod:`atsg.detect.oriented`). Arrays are padded by ``pad`` pixels on each side, to
    hold the precision ring."""

    points: Floats
    n: float
    tolerance: float
    pad: int = 0
    oriented: dict[float, OrientedLines] = field(default_factory=dict)
    ring: dict[float, OrientedRing] = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, int]:
        return int(self.points.shape[0]), int(self.points.shape[1])

    @property
    def nbytes(self) -> int:
        """The memory its arrays take, the oriented split included."""
        return (self.points.nbytes + sum(o.nbytes for o in self.oriented.values())
                + sum(r.nbytes for r in self.ring.values()))


def posed(grey: npt.NDArray[np.uint8], angle: int, mirrored: bool) -> npt.NDArray[np.uint8]:
    """Return ``grey`` mirrored (left to right) if asked, then turned ``angle`` degrees
    counter-clockwise on a white canvas large enough to hold it."""
    g = np.fliplr(grey) if mirrored else grey
    if angle % 90 == 0:
        return np.ascontiguousarray(np.rot90(g, (angle // 90) % 4))
    h, w = g.shape
    m = cv2.getRotationMatrix2D((w / 2, h / 2), angle, 1.0)
    c, s = abs(m[0, 0]), abs(m[0, 1])
    nw, nh = int(np.ceil(w * c + h * s)), int(np.ceil(w * s + h * c))
    m[0, 2] += nw / 2 - w / 2
    m[1, 2] += nh / 2 - h / 2
    out = cv2.warpAffine(np.ascontiguousarray(g), m, (nw, nh), flags=cv2.INTER_LINEAR, borderValue=255)
    return np.asarray(out, dtype=np.uint8)


def _tight(lines: Mask) -> Mask:
    rows, cols = np.flatnonzero(lines.any(axis=1)), np.flatnonzero(lines.any(axis=0))
    if rows.size == 0:
        return lines
    return np.ascontiguousarray(lines[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1])


def make_pose(t: Template, scale: float, angle: int, mirrored: bool, f: int, config: ChamferConfig,
              dpi: float) -> Pose | None:
    """Return the template at ``scale`` (of its own size, drawn at ``dpi``), turned and mirrored, pooled
    by ``f``; None if it is too small."""
    h, w = t.grey.shape
    k = scale * dpi / t.dpi
    size = (max(1, round(w * k)), max(1, round(h * k)))
    if min(size) < config.min_pose_px:
        return None
    interp = cv2.INTER_AREA if k < 1 else cv2.INTER_LINEAR
    g = np.asarray(cv2.resize(t.grey, size, interpolation=interp), dtype=np.uint8)
    # Shrunk lines turn grey: a lenient level keeps them drawn, as they are in a smaller drawing.
    lines = _tight(ink_of(posed(g, angle, mirrored), max(config.ink, config.shrunk_ink) if k < 1 else config.ink))
    tolerance = tolerance_for((lines.shape[0], lines.shape[1]), config, dpi)
    if f > 1:
        lines = pool(lines, f)
    n = float(lines.sum())
    if n == 0:
        return None
    # Precision looks at the silhouette and a thin ring around it (see orient): room for the ring.
    ring = int(np.clip(round(config.ring * min(lines.shape)), 1, ipx(config.ring_max_mm, dpi)))
    points = np.pad(lines, ring).astype(np.float32) / np.float32(n)
    return Pose(points, n, tolerance, ring)


def distinct_poses(t: Template, config: ChamferConfig) -> tuple[tuple[int, bool], ...]:
    """Return the poses of ``config`` that draw the template differently (a circle needs one, a
    rectangle two or four), so that symmetric parts are not searched eight times over."""
    kept: list[tuple[tuple[int, bool], Mask]] = []
    thicken = np.ones((config.same_pose_px, config.same_pose_px), np.uint8)
    for angle, mirrored in config.poses:
        lines = _tight(ink_of(posed(t.grey, angle, mirrored), config.ink))
        thick = cv2.dilate(lines.astype(np.uint8), thicken) > 0
        same = False
        for _, other in kept:
            if other.shape == thick.shape:
                inter = float((other & thick).sum())
                if inter / max(1.0, float((other | thick).sum())) > config.same_pose:
                    same = True
                    break
        if not same:
            kept.append(((angle, mirrored), thick))
    return tuple(p for p, _ in kept)


def level_for(t: Template, scale: float, config: ChamferConfig, dpi: float) -> int:
    """Return the pooling factor for the coarse search of ``t`` at ``scale`` in an image at ``dpi``."""
    side = min(t.grey.shape) * scale * dpi / t.dpi
    return next((f for f in config.levels if side / f >= config.min_coarse_px), 1)


BINS = 4
_NOISE = 3e-7


def direction_bins(ink: Mask, config: ChamferConfig) -> tuple[tuple[Mask, ...], tuple[Mask, ...]]:
    """Split drawn pixels by the direction of their line (modulo 180 degrees), from the structure
    tensor of the blurred drawing, which is stable at a line's centre where the gradient vanishes.

    Returns, per bin of ``180 / BINS`` degrees, the pixels within 45 degrees of the bin's centre
    (each pixel lands in its two nearest bins) and the pixels whose nearest bin it is.
    """
    f = cv2.GaussianBlur(ink.astype(np.float32), (0, 0), config.blur_px)
    gx = cv2.Sobel(f, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(f, cv2.CV_32F, 0, 1, ksize=3)
    box = (config.tensor_px, config.tensor_px)
    jxx = cv2.boxFilter(gx * gx, -1, box)
    jyy = cv2.boxFilter(gy * gy, -1, box)
    jxy = cv2.boxFilter(gx * gy, -1, box)
    # The dominant gradient direction is normal to the line. In double-angle form (modulo 180 degrees
    # becomes modulo 360) the line's direction is the vector (u, v) below, and bin k's centre lies at
    # 90 * k degrees: a pixel is within 45 degrees of bin k when (u, v) points within 90 degrees of that
    # centre (a sign test), and nearest to it when that axis dominates. No angle is computed.
    u = jyy - jxx
    v = -2.0 * jxy
    # Rounding noise on an upright or diagonal line is no direction: below about a millionth of a
    # degree the two components count as zero (as single-precision angles would round them).
    u = np.where(np.abs(u) < _NOISE * np.abs(v), 0.0, u)
    v = np.where(np.abs(v) < _NOISE * np.abs(u), 0.0, v)
    flat = (u == 0) & (v == 0)  # no direction at all: taken as running at 90 degrees (bin 2)
    across = np.abs(u) >= np.abs(v)
    loose = (np.asarray(ink & (u > 0), dtype=np.bool_), np.asarray(ink & (v > 0), dtype=np.bool_),
             np.asarray(ink & ((u < 0) | flat), dtype=np.bool_), np.asarray(ink & (v < 0), dtype=np.bool_))
    strict = (np.asarray(ink & across & (u >= 0) & ~flat, dtype=np.bool_),
              np.asarray(ink & ~across & (v > 0), dtype=np.bool_),
              np.asarray(ink & ((across & (u < 0)) | flat), dtype=np.bool_),
              np.asarray(ink & ~across & (v < 0), dtype=np.bool_))
    return loose, strict
