"""The coarse-to-fine search of :mod:`atsg.detect.chamfer`: where a template's poses match in an image.

Coverage is computed everywhere by correlation (``cv2.matchTemplate``) on the max-pooled image, at every
other scale of the ladder and every pose; the best peaks per part type are then placed where their
plain coverage peaks at full resolution, at their scale and the two neighbouring ones, and scored there
by :func:`oriented_at`, the harmonic mean of oriented coverage and precision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from .chamfer import (
    BINS,
    Floats,
    Mask,
    OrientedPose,
    Pose,
    PoseCache,
    Template,
    closeness_of,
    direction_bins,
    distance,
    ink_of,
    level_for,
    make_pose,
    orient,
    pool,
)
from .config import REFERENCE_DPI, DetectorConfig
from .marks import line_art
from .nms import nms

__all__ = ["Hit", "OrientedPose", "Scene", "cached_pose", "claim", "claimed_share", "coarse_candidates", "oriented_at",
           "refine"]


@dataclass(frozen=True, slots=True)
class Hit:
    """A scored match: the box in image pixels, the score, the template's index, the pose."""

    box: tuple[float, float, float, float]
    score: float
    template: int
    scale: float
    pose: tuple[int, bool]


class Scene:
    """An instruction image at ``dpi`` prepared for matching: drawn pixels (without marks: step numbers,
    dashes; see :mod:`atsg.detect.marks`), closeness maps per pooling level, and
    the drawn pixels split by line direction for the oriented rescoring."""

    def __init__(self, grey: npt.NDArray[np.uint8], config: DetectorConfig, dpi: float = REFERENCE_DPI) -> None:
        self.ink = line_art(ink_of(grey, config.chamfer.ink), config.marks, dpi)
        self.inkf = self.ink.astype(np.float32)
        self.config = config
        self.dpi = dpi
        self.levels: dict[tuple[int, float], Floats] = {}
        self._distance: dict[int, Floats | None] = {}  # per pooling factor: tolerances share one transform
        self._bin_distance: tuple[Floats | None, ...] | None = None
        self._oriented: dict[float, tuple[tuple[Floats, ...], tuple[Floats, ...]]] = {}
        self._bins: tuple[tuple[Mask, ...], tuple[Mask, ...]] | None = None

    def near(self, f: int, tolerance: float) -> Floats:
        """Return the closeness map pooled by ``f`` for a ``tolerance`` in full-resolution pixels."""
        key = (f, tolerance)
        if key not in self.levels:
            pooled = pool(self.ink, f)
            if f not in self._distance:
                self._distance[f] = distance(pooled)
            self.levels[key] = closeness_of(self._distance[f], pooled.shape, max(1.0, tolerance / f))
        return self.levels[key]

    def oriented(self, tolerance: float) -> tuple[tuple[Floats, ...], tuple[Floats, ...]]:
        """Return, per direction bin, the closeness to lines of about that direction (within 45
        degrees) and the drawn pixels whose direction is nearest to that bin."""
        if tolerance not in self._oriented:
            if self._bins is None:
                self._bins = direction_bins(self.ink, self.config.chamfer)
            loose, strict = self._bins
            if self._bin_distance is None:
                self._bin_distance = tuple(distance(m) for m in loose)
            self._oriented[tolerance] = (tuple(closeness_of(d, self.ink.shape, tolerance) for d in self._bin_distance),
                                         tuple(m.astype(np.float32) for m in strict))
        return self._oriented[tolerance]


def _peaks(score: Floats, floor: float, limit: int, side: int) -> list[tuple[int, int, float]]:
    """Return up to ``limit`` local maxima (in squares of ``side``) of ``score`` at or above ``floor``,
    as (x, y, value)."""
    if score.size == 0 or float(score.max()) < floor:
        return []
    # Few points reach the floor: the local-maximum test runs on their bounding box only (a neighbour
    # outside it is below the floor, so it cannot beat them).
    found = cv2.findNonZero((score >= floor).view(np.uint8))
    xs, ys = found.reshape(-1, 2)[:, 0], found.reshape(-1, 2)[:, 1]
    r = side // 2
    x0, y0 = max(0, int(xs.min()) - r), max(0, int(ys.min()) - r)
    box = score[y0:int(ys.max()) + r + 1, x0:int(xs.max()) + r + 1]
    vals = score[ys, xs]
    local = vals >= cv2.dilate(box, np.ones((side, side), np.uint8))[ys - y0, xs - x0]
    xs, ys, vals = xs[local], ys[local], vals[local]
    top = np.argsort(-vals, kind="stable")[:limit]
    return [(int(xs[i]), int(ys[i]), float(vals[i])) for i in top]


def coarse_candidates(scene: Scene, t: Template, index: int, poses: tuple[tuple[int, bool], ...],
                      threshold: float, cache: PoseCache, within: tuple[float, float] = (0.0, math.inf)) -> list[Hit]:
    """Return coverage peaks of ``t`` over every other scale (those ``within`` the range given) and
    every pose, as coarse hits in image pixels (their score is the coarse coverage, not yet the final
    score)."""
    chamfer, search = scene.config.chamfer, scene.config.search
    h, w = scene.ink.shape
    hits: list[Hit] = []
    for si in range(0, len(chamfer.scales), 2):
        scale = chamfer.scales[si]
        if not within[0] <= scale <= within[1]:
            continue
        f = level_for(t, scale, chamfer, scene.dpi)
        for pose in poses:
            p = cached_pose(cache, t, si, pose, f, scene)
            if p is None:
                continue
            near = scene.near(f, p.tolerance)
            if p.shape[0] > near.shape[0] or p.shape[1] > near.shape[1]:
                continue
            cover = np.asarray(cv2.matchTemplate(near, p.points, cv2.TM_CCORR), dtype=np.float32)
            ph, pw = p.shape
            d = p.pad
            for x, y, v in _peaks(cover, threshold * search.coarse, search.candidates, search.peak_px):
                box = (float((x + d) * f), float((y + d) * f), float(min(w, (x + pw - d) * f)),
                       float(min(h, (y + ph - d) * f)))
                hits.append(Hit(box, v, index, scale, pose))
    if not hits:
        return []
    boxes = np.array([hit.box for hit in hits], np.float32)
    keep = nms(boxes, np.array([hit.score for hit in hits], np.float32), search.coarse_overlap, search.candidates)
    return [hits[i] for i in keep]


def _window(scene: Scene, hit: Hit, shape: tuple[int, int], slack: int) -> tuple[int, int, int, int] | None:
    h, w = scene.ink.shape
    ph, pw = shape
    cx, cy = (hit.box[0] + hit.box[2]) / 2, (hit.box[1] + hit.box[3]) / 2
    x0, y0 = max(0, round(cx - pw / 2) - slack), max(0, round(cy - ph / 2) - slack)
    x1, y1 = min(w, round(cx + pw / 2) + slack + 1), min(h, round(cy + ph / 2) + slack + 1)
    if x1 - x0 < pw or y1 - y0 < ph:
        return None
    return x0, y0, x1, y1


def _placed(scene: Scene, p: Pose, x: int, y: int) -> tuple[OrientedPose, tuple[Floats, ...], tuple[Floats, ...],
                                                            tuple[slice, slice]]:
    """Return ``p``'s oriented split, the scene's oriented maps at its tolerance, and its window at (x, y)."""
    if p.tolerance not in p.oriented:
        p.oriented[p.tolerance] = orient(p, p.tolerance, scene.config.chamfer)
    near, strict = scene.oriented(p.tolerance)
    ph, pw = p.shape
    return p.oriented[p.tolerance], near, strict, (slice(y, y + ph), slice(x, x + pw))


def _explains(strict: tuple[Floats, ...], o: OrientedPose, win: tuple[slice, slice]) -> Floats:
    """Return, per drawn pixel of the window, how well the pose's lines explain it (0..1)."""
    out = strict[0][win] * o.near[0]
    for k in range(1, BINS):
        out += strict[k][win] * o.near[k]
    return out


def oriented_at(scene: Scene, p: Pose, x: int, y: int, claimed: Floats | None = None) -> float:
    """Return the score of ``p`` placed at ``(x, y)``: the harmonic mean of oriented coverage
    (template lines near image lines of about their direction) and oriented precision (drawn pixels
    in the silhouette and its ring near template lines of about their direction).

    Drawn pixels ``claimed`` (1.0) by parts already found are not held against precision where ``p``
    does not explain them: a screw drawn over a plate is the screw's, not clutter on the plate."""
    o, near, strict, win = _placed(scene, p, x, y)
    cover = sum(float(np.vdot(near[k][win], o.points[k])) for k in range(BINS))
    explains = _explains(strict, o, win)
    explained = float(explains.sum())
    inside = float(np.vdot(scene.inkf[win], o.mask))
    # Too little drawn inside the silhouette to judge precision: the part is not there.
    if inside < scene.config.search.inside * p.n:
        return 0.0
    if claimed is not None:
        inside -= float(np.vdot(claimed[win], scene.inkf[win] * o.mask - explains))
    precision = explained / inside if inside > 0 else 0.0
    return 2 * cover * precision / (cover + precision) if cover + precision > 0 else 0.0


def claimed_share(scene: Scene, p: Pose, x: int, y: int, claimed: Floats) -> float:
    """Return the share of what ``p`` placed at ``(x, y)`` explains that is already ``claimed``."""
    o, _, strict, win = _placed(scene, p, x, y)
    explains = _explains(strict, o, win)
    total = float(explains.sum())
    return float(np.vdot(explains, claimed[win])) / total if total > 0 else 0.0


def claim(scene: Scene, p: Pose, x: int, y: int, claimed: Floats, share: float) -> None:
    """Mark in ``claimed`` the drawn pixels that ``p`` placed at ``(x, y)`` explains (at least ``share``)."""
    o, _, strict, win = _placed(scene, p, x, y)
    np.maximum(claimed[win], (_explains(strict, o, win) >= share).astype(np.float32), out=claimed[win])


def cached_pose(cache: PoseCache, t: Template, si: int, pose: tuple[int, bool], f: int, scene: Scene) -> Pose | None:
    """Return the pose of ``t`` at scale index ``si``, pooled by ``f``, at the scene's dpi, from ``cache``
    or made anew."""
    key = (si, f, pose, scene.dpi)
    if key not in cache:
        cache[key] = make_pose(t, scene.config.chamfer.scales[si], pose[0], pose[1], f, scene.config.chamfer,
                               scene.dpi)
    return cache[key]


def refine(scene: Scene, t: Template, hit: Hit, threshold: float, cache: PoseCache) -> Hit:
    """Return ``hit`` rescored at full resolution: placed where its plain coverage peaks a few pixels
    around its coarse position, at its scale and (when that comes close to ``threshold``) the two
    neighbouring ones, scored by :func:`oriented_at`. A hit whose plain coverage is already far below
    ``threshold`` is not rescored: its score is that coverage."""
    chamfer, search = scene.config.chamfer, scene.config.search
    si = chamfer.scales.index(hit.scale)
    slack = 2 * level_for(t, hit.scale, chamfer, scene.dpi) + search.slack_px
    best = Hit(hit.box, 0.0, hit.template, hit.scale, hit.pose)
    for sj in (si, si - 1, si + 1):
        if not 0 <= sj < len(chamfer.scales) or (sj != si and best.score < search.neighbours * threshold):
            continue
        q = cached_pose(cache, t, sj, hit.pose, 1, scene)
        win = None if q is None else _window(scene, hit, q.shape, slack)
        if q is None or win is None:
            continue
        x0, y0, x1, y1 = win
        plain = cv2.matchTemplate(scene.near(1, q.tolerance)[y0:y1, x0:x1], q.points, cv2.TM_CCORR)
        y, x = np.unravel_index(int(np.argmax(plain)), plain.shape)
        if sj == si and float(plain[y, x]) < search.plain * threshold:
            return Hit(hit.box, float(plain[y, x]), hit.template, hit.scale, hit.pose)
        s = oriented_at(scene, q, x0 + int(x), y0 + int(y))
        if s > best.score:
            bx, by = float(x0 + x + q.pad), float(y0 + y + q.pad)
            best = Hit((bx, by, bx + q.shape[1] - 2 * q.pad, by + q.shape[0] - 2 * q.pad), min(1.0, s), hit.template,
                       chamfer.scales[sj], hit.pose)
    return best
