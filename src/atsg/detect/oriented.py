"""The oriented rescoring of :mod:`atsg.detect.search`: a pose placed at one position in an image, scored by
the harmonic mean of oriented coverage and oriented precision (both through line directions in four bins
of 45 degrees, :func:`atsg.detect.chamfer.direction_bins`).

A pose's oriented split comes in two parts, each made once and kept on the pose: its line pixels by
direction bin (:class:`OrientedLines`, a few bytes a line pixel: coverage is a gather at those pixels),
and the closeness maps of its own lines inside its silhouette and ring (:class:`OrientedRing`, dense:
precision needs them). The second costs most to make and to keep, and is not needed where coverage alone
rules the match out: precision is at most 1, so the score is at most ``2c / (1 + c)`` for coverage ``c``
(:func:`score_bound`), and a candidate whose bound cannot reach what it must beat is never given a ring.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
import numpy.typing as npt

from .chamfer import BINS, Floats, Mask, Pose, closeness, direction_bins, silhouette
from .config import ChamferConfig
from .scene import Scene

Index = npt.NDArray[np.intp]


@dataclass(frozen=True, slots=True, eq=False)
class OrientedLines:
    """A full-resolution pose's line pixels, by the direction bin nearest to their line: per bin, their
    rows and columns in the pose's array (bin ``k`` holds ``ys[starts[k]:starts[k + 1]]``), and which bins
    each pixel of the pose's array lies within 45 degrees of (bit ``k`` of ``loose``: what its ring is made
    from, so that the directions are not taken twice)."""

    ys: Index
    xs: Index
    starts: tuple[int, ...]
    n: float
    loose: npt.NDArray[np.uint8]
    _flat: dict[tuple[int, int], Index] = field(default_factory=dict)

    @property
    def nbytes(self) -> int:
        return self.ys.nbytes + self.xs.nbytes + self.loose.nbytes + sum(a.nbytes for a in self._flat.values())

    def flat(self, shape: tuple[int, int]) -> Index:
        """Return the line pixels as indices into a scene's closeness maps of all bins (``(BINS, *shape)``,
        raveled) for a placement at (0, 0): a placement at (x, y) adds ``y * shape[1] + x``. Kept for the
        last shape only (images differ in size)."""
        if shape not in self._flat:
            h, w = shape
            bins = np.repeat(np.arange(BINS, dtype=np.intp), np.diff(self.starts))
            self._flat.clear()
            self._flat[shape] = (bins * (h * w) + self.ys * w + self.xs).astype(np.intp)
        return self._flat[shape]


@dataclass(frozen=True, slots=True, eq=False)
class OrientedRing:
    """Where a pose's precision looks (its silhouette and a ring around it, ``mask``), and there, per
    bin, the closeness to its lines within 45 degrees of that bin (``near[k]``, one array of all bins, so
    that the drawn pixels of a placement gather their own bin's closeness at once)."""

    near: Floats
    mask: Mask

    @property
    def nbytes(self) -> int:
        return self.mask.nbytes + self.near.nbytes


def oriented_lines(p: Pose, config: ChamferConfig) -> OrientedLines:
    """Return ``p``'s line pixels split by direction bin (made once, kept on ``p``)."""
    if p.tolerance not in p.oriented:
        lines = p.points > 0
        loose, strict = direction_bins(lines, config)
        pts = [np.nonzero(m) for m in strict]
        starts = tuple(int(v) for v in np.cumsum([0, *(len(y) for y, _ in pts)]))
        ys = np.concatenate([y for y, _ in pts]).astype(np.intp)
        xs = np.concatenate([x for _, x in pts]).astype(np.intp)
        bits = np.zeros(lines.shape, np.uint8)
        for k, m in enumerate(loose):
            bits[m] |= np.uint8(1 << k)
        p.oriented[p.tolerance] = OrientedLines(ys, xs, starts, p.n, bits)
    out: OrientedLines = p.oriented[p.tolerance]
    return out


def oriented_ring(p: Pose, config: ChamferConfig) -> OrientedRing:
    """Return ``p``'s silhouette with its ring, and per bin the closeness to its lines there (made once,
    kept on ``p``): a part drawn loose has white space around it, a look-alike shape inside another
    drawing has lines right beside it."""
    if p.tolerance not in p.ring:
        lines = p.points > 0
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * p.pad + 1, 2 * p.pad + 1))
        mask = np.asarray(cv2.dilate(silhouette(lines).astype(np.uint8), kernel), dtype=np.float32)
        bits = oriented_lines(p, config).loose
        loose = [(bits & np.uint8(1 << k)) > 0 for k in range(BINS)]
        p.ring[p.tolerance] = OrientedRing(np.stack([closeness(m, p.tolerance) * mask for m in loose]), mask > 0)
    out: OrientedRing = p.ring[p.tolerance]
    return out


def score_bound(cover: float) -> float:
    """Return the highest score a placement of oriented coverage ``cover`` can reach (precision 1)."""
    return 2 * cover / (cover + 1) if cover > 0 else 0.0


def oriented_cover(scene: Scene, p: Pose, x: int, y: int) -> float:
    """Return the oriented coverage of ``p`` placed at ``(x, y)``: the mean, over its line pixels, of the
    closeness to image lines of about their direction (within 45 degrees)."""
    o = oriented_lines(p, scene.config.chamfer)
    near, _ = scene.oriented(p.tolerance)
    h, w = scene.ink.shape
    return float(np.take(near.reshape(-1), o.flat((h, w)) + (y * w + x)).sum(dtype=np.float64)) / o.n


def _explains(scene: Scene, p: Pose, x: int, y: int) -> tuple[Floats, OrientedRing, tuple[slice, slice]]:
    """Return, per drawn pixel of the window of ``p`` at (x, y), how well the pose's lines explain it (0..1)."""
    ring = oriented_ring(p, scene.config.chamfer)
    _, strict = scene.oriented(p.tolerance)
    ph, pw = p.shape
    win = (slice(y, y + ph), slice(x, x + pw))
    out = strict[0][win] * ring.near[0]
    for k in range(1, BINS):
        out += strict[k][win] * ring.near[k]
    return out, ring, win


def oriented_at(scene: Scene, p: Pose, x: int, y: int, claimed: Floats | None = None, beat: float = 0.0) -> float:
    """Return the score of ``p`` placed at ``(x, y)``: the harmonic mean of oriented coverage
    (:func:`oriented_cover`) and oriented precision (drawn pixels in the silhouette and its ring near
    template lines of about their direction).

    Drawn pixels ``claimed`` (1.0) by parts already found are not held against precision where ``p``
    does not explain them: a screw drawn over a plate is the screw's, not clutter on the plate.
    Without ``claimed``, a placement whose :func:`score_bound` stays below ``beat`` is not scored:
    that bound (below ``beat``) is returned instead."""
    cover = oriented_cover(scene, p, x, y)
    if claimed is None and score_bound(cover) < beat:
        return score_bound(cover)
    if claimed is None:
        # Only drawn pixels count, and few pixels are drawn: they are gathered, not the window multiplied.
        ring = oriented_ring(p, scene.config.chamfer)
        ys, xs, bins = scene.drawn().within(x, y, p.shape[1], p.shape[0])
        ys, xs = ys - y, xs - x
        explained = float(ring.near[bins, ys, xs].sum(dtype=np.float64))
        inside = float(np.count_nonzero(ring.mask[ys, xs]))
    else:
        explains, ring, win = _explains(scene, p, x, y)
        explained = float(explains.sum())
        drawn = scene.ink[win] & ring.mask
        inside = float(np.count_nonzero(drawn))
    # Too little drawn inside the silhouette to judge precision: the part is not there.
    if inside < scene.config.search.inside * p.n:
        return 0.0
    if claimed is not None:
        inside -= float(np.vdot(claimed[win], drawn.astype(np.float32) - explains))
    precision = explained / inside if inside > 0 else 0.0
    return 2 * cover * precision / (cover + precision) if cover + precision > 0 else 0.0


def claimed_share(scene: Scene, p: Pose, x: int, y: int, claimed: Floats) -> float:
    """Return the share of what ``p`` placed at ``(x, y)`` explains that is already ``claimed``."""
    explains, _, win = _explains(scene, p, x, y)
    total = float(explains.sum())
    return float(np.vdot(explains, claimed[win])) / total if total > 0 else 0.0


def claim(scene: Scene, p: Pose, x: int, y: int, claimed: Floats, share: float) -> None:
    """Mark in ``claimed`` the drawn pixels that ``p`` placed at ``(x, y)`` explains (at least ``share``)."""
    explains, _, win = _explains(scene, p, x, y)
    np.maximum(claimed[win], (explains >= share).astype(np.float32), out=claimed[win])
