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

from .chamfer import Floats, Pose, PoseCache, Template, level_for, make_pose
from .nms import nms
from .oriented import claim, claimed_share, oriented_at
from .scene import Scene

__all__ = ["Hit", "Scene", "cached_pose", "claim", "claimed_share", "coarse_candidates", "oriented_at", "refine"]


@dataclass(frozen=True, slots=True)
class Hit:
    """A scored match: the box in image pixels, the score, the template's index, the pose."""

    box: tuple[float, float, float, float]
    score: float
    template: int
    scale: float
    pose: tuple[int, bool]


Peaks = tuple[npt.NDArray[np.int32], npt.NDArray[np.int32], Floats]


def _peaks(score: Floats, floor: float, limit: int, side: int) -> Peaks | None:
    """Return up to ``limit`` local maxima (in squares of ``side``) of ``score`` at or above ``floor``,
    best first, as arrays of x, y and value; None when there is none."""
    if score.size == 0 or float(score.max()) < floor:
        return None
    # Few points reach the floor: the local-maximum test runs on their bounding box only (a neighbour
    # outside it is below the floor, so it cannot beat them).
    found = cv2.findNonZero((score >= floor).view(np.uint8)).reshape(-1, 2)
    xs, ys = found[:, 0], found[:, 1]
    r = side // 2
    x0, y0 = max(0, int(xs.min()) - r), max(0, int(ys.min()) - r)
    box = score[y0:int(ys.max()) + r + 1, x0:int(xs.max()) + r + 1]
    vals = score[ys, xs]
    local = vals >= cv2.dilate(box, np.ones((side, side), np.uint8))[ys - y0, xs - x0]
    xs, ys, vals = xs[local], ys[local], vals[local]
    top = np.argsort(-vals, kind="stable")[:limit]
    return xs[top], ys[top], vals[top]


def coarse_candidates(scene: Scene, t: Template, index: int, poses: tuple[tuple[int, bool], ...],
                      threshold: float, cache: PoseCache, within: tuple[float, float] = (0.0, math.inf)) -> list[Hit]:
    """Return coverage peaks of ``t`` over every other scale (those ``within`` the range given) and
    every pose, as coarse hits in image pixels (their score is the coarse coverage, not yet the final
    score)."""
    chamfer, search = scene.config.chamfer, scene.config.search
    h, w = scene.ink.shape
    # Thousands of peaks per part type, of which the suppression keeps a few dozen: they stay arrays
    # (boxes, scores, and where they came from) until then.
    xy: list[npt.NDArray[np.int32]] = []
    scores: list[Floats] = []
    origins: list[tuple[float, tuple[int, bool]]] = []
    sizes: list[tuple[int, int, int, int, int]] = []  # per peak array: pad, width, height, pooling, count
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
            (ph, pw), d = p.shape, p.pad
            found = _peaks(cover, threshold * search.coarse, search.candidates, search.peak_px)
            if found is None:
                continue
            xy.append(found[0])
            xy.append(found[1])
            scores.append(found[2])
            sizes.append((d, pw, ph, f, len(found[0])))
            origins.extend([(scale, pose)] * len(found[0]))
    if not scores:
        return []
    # The boxes of every peak at once (a few dozen per pose, in hundreds of poses).
    xs, ys = (np.concatenate(xy[k::2]).astype(np.int64) for k in (0, 1))
    counts = [c[4] for c in sizes]
    pad, wide, high, by = (np.repeat(np.array([c[k] for c in sizes], np.int64), counts) for k in range(4))
    box = np.stack(((xs + pad) * by, (ys + pad) * by, np.minimum(w, (xs + wide - pad) * by),
                    np.minimum(h, (ys + high - pad) * by)), axis=1)
    score = np.concatenate(scores)
    keep = nms(box.astype(np.float32), score, search.coarse_overlap, search.candidates)
    out = []
    for i in keep:
        b = box[i]
        out.append(Hit((float(b[0]), float(b[1]), float(b[2]), float(b[3])), float(score[i]), index, *origins[i]))
    return out


def _window(scene: Scene, hit: Hit, shape: tuple[int, int], slack: int) -> tuple[int, int, int, int] | None:
    h, w = scene.ink.shape
    ph, pw = shape
    cx, cy = (hit.box[0] + hit.box[2]) / 2, (hit.box[1] + hit.box[3]) / 2
    x0, y0 = max(0, round(cx - pw / 2) - slack), max(0, round(cy - ph / 2) - slack)
    x1, y1 = min(w, round(cx + pw / 2) + slack + 1), min(h, round(cy + ph / 2) + slack + 1)
    if x1 - x0 < pw or y1 - y0 < ph:
        return None
    return x0, y0, x1, y1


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
        # What this placement must beat: its own scale's the share of the threshold from which the
        # neighbours are tried (below it the candidate is dropped either way), a neighbour's the best so far.
        beat = search.neighbours * threshold if sj == si else best.score
        s = oriented_at(scene, q, x0 + int(x), y0 + int(y), beat=beat)
        if s > best.score:
            bx, by = float(x0 + x + q.pad), float(y0 + y + q.pad)
            best = Hit((bx, by, bx + q.shape[1] - 2 * q.pad, by + q.shape[0] - 2 * q.pad), min(1.0, s), hit.template,
                       chamfer.scales[sj], hit.pose)
    return best
