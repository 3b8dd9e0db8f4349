"""The line-art rasteriser: white parts with black outlines, hidden lines removed.

A z-buffer at ``ss`` times the output resolution records, per pixel, the nearest face's surface group,
part instance and tone. Lines are drawn where the visible group changes: thick where the instance
changes (silhouettes), thin between two surfaces of one part (creases), and thick where one surface
folds behind itself (a depth jump). Downsampling by ``ss`` anti-aliases the result. The instance buffer
is what the ground truth is read from: which parts show, where, and how much of each.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from .camera import Camera
from .geometry import Mesh

NOTHING = -1  # the instance id of paper
TOOL = -2  # the instance id of drawn things that are no part (a hex key)


@dataclass(frozen=True, slots=True)
class Solid:
    """A mesh in world coordinates and the part instance it belongs to (``TOOL`` for a tool)."""

    mesh: Mesh
    instance: int


@dataclass(frozen=True, slots=True, eq=False)
class Raster:
    """A rendering at ``ss`` times the output resolution: the grey image and, per pixel, the visible
    instance; ``own`` is how many output pixels each instance covers when drawn alone."""

    grey: NDArray[np.uint8]
    ids: NDArray[np.int32]
    own: Mapping[int, int]
    ss: int


def _shifted_or(mask: NDArray[np.bool_], k: int, axis: int) -> NDArray[np.bool_]:
    out = mask.copy()
    lo = -(k // 2)
    for s in range(lo, lo + k):
        if s == 0:
            continue
        if axis == 1:
            if s > 0:
                out[:, s:] |= mask[:, :-s]
            else:
                out[:, :s] |= mask[:, -s:]
        elif s > 0:
            out[s:, :] |= mask[:-s, :]
        else:
            out[:s, :] |= mask[-s:, :]
    return out


def dilate(mask: NDArray[np.bool_], k: int) -> NDArray[np.bool_]:
    """Return ``mask`` grown by a ``k`` x ``k`` square (a line of width ``k`` from a 1-pixel one)."""
    if k <= 1:
        return mask
    return _shifted_or(_shifted_or(mask, k, 1), k, 0)


@dataclass(frozen=True, slots=True, eq=False)
class _Faces:
    """Every face of a scene on screen: face ``f``'s corners are ``xyz[start[f]:start[f] + count[f]]``
    (x, y at ``ss`` times the resolution, depth in mm), with its scene-unique group, instance and tone."""

    xyz: NDArray[np.float64]
    start: NDArray[np.int64]
    count: NDArray[np.int64]
    values: tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]  # group, instance, tone


def _faces(solids: Sequence[Solid], camera: Camera, ss: int) -> _Faces:
    cam = Camera(camera.azimuth, camera.elevation, camera.scale * ss, camera.cx * ss, camera.cy * ss)
    xyz: list[NDArray[np.float64]] = []
    counts: list[int] = []
    groups: list[int] = []
    insts: list[int] = []
    tones: list[int] = []
    g0 = 0
    for solid in solids:
        m = solid.mesh
        if not m.faces:
            continue
        p = cam.project(m.vertices)
        xyz.append(p[np.fromiter((i for f in m.faces for i in f), dtype=np.int64)])
        counts.extend(len(f) for f in m.faces)
        groups.extend(g0 + g for g in m.groups)
        insts.extend([solid.instance] * len(m.faces))
        tones.extend(m.tones)
        g0 += m.group_count
    count = np.asarray(counts, dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(count)[:-1]]).astype(np.int64) if len(count) else count
    return _Faces(np.concatenate(xyz) if xyz else np.zeros((0, 3)), start, count,
                  (np.asarray(groups, dtype=np.int64), np.asarray(insts, dtype=np.int64),
                   np.asarray(tones, dtype=np.int64)))


_STENCILS = np.asarray([4, 8, 16, 32, 64])  # faces whose box fits these are drawn many at a time
_CORNERS = np.asarray([3, 4, 8, 16, 40])  # and are padded to one of these corner counts


def _rasterise(faces: _Faces, size: tuple[int, int], zbuf: NDArray[np.float32],
               bufs: tuple[NDArray[Any], ...]) -> None:
    """Draw the convex ``faces`` into ``zbuf``, writing each face's group, instance and tone into ``bufs``
    where it is nearest. Faces go in batches of like size and corner count (the z-test does not depend
    on drawing order); large faces one by one, by scanlines."""
    if not len(faces.count):
        return
    w, h = size
    xyz, start, count = faces.xyz, faces.start, faces.count
    lo = np.stack([np.minimum.reduceat(xyz[:, q], start) for q in (0, 1)], axis=1)
    hi = np.stack([np.maximum.reduceat(xyz[:, q], start) for q in (0, 1)], axis=1)
    # The depth plane through three corners spread round each face: depth = a x + b y + c.
    v0, v1, v2 = xyz[start], xyz[start + count // 3], xyz[start + (2 * count) // 3]
    ax, ay, bx, by = v1[:, 0] - v0[:, 0], v1[:, 1] - v0[:, 1], v2[:, 0] - v0[:, 0], v2[:, 1] - v0[:, 1]
    det = ax * by - ay * bx
    flat = np.abs(det) >= 1e-6
    safe = np.where(flat, det, 1.0)
    dz1, dz2 = v1[:, 2] - v0[:, 2], v2[:, 2] - v0[:, 2]
    ga, gb = (dz1 * by - dz2 * ay) / safe, (dz2 * ax - dz1 * bx) / safe
    planes = np.stack([ga, gb, v0[:, 2] - ga * v0[:, 0] - gb * v0[:, 1]], axis=1)
    keep = flat & (hi[:, 0] >= 0) & (hi[:, 1] >= 0) & (lo[:, 0] < w) & (lo[:, 1] < h)
    span = np.ceil(hi) - np.floor(lo) + 1
    stx = np.searchsorted(_STENCILS, span[:, 0])
    sty = np.searchsorted(_STENCILS, span[:, 1])
    large = keep & ((stx >= len(_STENCILS)) | (sty >= len(_STENCILS)))
    for f in np.nonzero(large)[0]:
        v = xyz[start[f]:start[f] + count[f]]
        _large(v, planes[f], size, zbuf, bufs, [int(val[f]) for val in faces.values])
    small = np.nonzero(keep & ~large)[0]
    corners = np.searchsorted(_CORNERS, count[small])
    key = (stx[small] * 8 + sty[small]) * 8 + corners
    for k in np.unique(key):
        pick = small[key == k]
        sx, sy = int(_STENCILS[stx[pick[0]]]), int(_STENCILS[sty[pick[0]]])
        nc = int(_CORNERS[corners[key == k][0]]) if corners[key == k][0] < len(_CORNERS) else int(count[pick].max())
        step = max(1, 1_500_000 // (sx * sy * nc))
        for c0 in range(0, len(pick), step):
            chunk = pick[c0:c0 + step]
            # A repeated corner adds an edge of length 0, whose edge test every pixel passes.
            j = np.minimum(np.arange(nc)[None, :], count[chunk][:, None] - 1)
            verts = xyz[start[chunk][:, None] + j]
            _batch(verts, planes[chunk], (sx, sy), size, zbuf, bufs, [val[chunk] for val in faces.values])


def _batch(verts: NDArray[np.float64], planes: NDArray[np.float64], sten: tuple[int, int], size: tuple[int, int],
           zbuf: NDArray[np.float32], bufs: tuple[NDArray[Any], ...], values: list[NDArray[np.int64]]) -> None:
    w, h = size
    ox = np.floor(verts[:, :, 0].min(axis=1))
    oy = np.floor(verts[:, :, 1].min(axis=1))
    px = ox[:, None, None] + np.arange(sten[0], dtype=np.float64)[None, None, :]
    py = oy[:, None, None] + np.arange(sten[1], dtype=np.float64)[None, :, None]
    cx, cy = px + 0.5, py + 0.5
    x, y = verts[:, :, 0], verts[:, :, 1]
    area = (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1)
    sgn = np.sign(area)[:, None, None]
    inside = (px >= 0) & (py >= 0) & (px < w) & (py < h)
    n = verts.shape[1]
    for k in range(n):
        x0_, y0_ = x[:, k][:, None, None], y[:, k][:, None, None]
        x1_, y1_ = x[:, (k + 1) % n][:, None, None], y[:, (k + 1) % n][:, None, None]
        inside = inside & (((x1_ - x0_) * (cy - y0_) - (y1_ - y0_) * (cx - x0_)) * sgn >= 0)
    ti, yi, xi = np.nonzero(inside)
    if len(ti) == 0:
        return
    fx = np.broadcast_to(px, inside.shape)[ti, yi, xi]
    fy = np.broadcast_to(py, inside.shape)[ti, yi, xi]
    depth = planes[ti, 0] * (fx + 0.5) + planes[ti, 1] * (fy + 0.5) + planes[ti, 2]
    pix = fy.astype(np.int64) * w + fx.astype(np.int64)
    order = np.lexsort((-depth, pix))
    pix, depth, ti = pix[order], depth[order], ti[order]
    first = np.ones(len(pix), dtype=bool)
    first[1:] = pix[1:] != pix[:-1]
    pix, depth, ti = pix[first], depth[first], ti[first]
    flat = zbuf.reshape(-1)
    win = depth > flat[pix]
    pix, ti = pix[win], ti[win]
    flat[pix] = depth[win]
    for buf, val in zip(bufs, values, strict=True):
        buf.reshape(-1)[pix] = val[ti]


def _large(v: NDArray[np.float64], plane: NDArray[np.float64], size: tuple[int, int], zbuf: NDArray[np.float32],
           bufs: tuple[NDArray[Any], ...], values: list[int]) -> None:
    """Draw one large convex face by scanlines: each pixel row's span lies between its edge crossings."""
    w, h = size
    y0, y1 = max(0, int(np.floor(v[:, 1].min()))), min(h, int(np.ceil(v[:, 1].max())) + 1)
    x0, x1 = max(0, int(np.floor(v[:, 0].min()))), min(w, int(np.ceil(v[:, 0].max())) + 1)
    if x0 >= x1 or y0 >= y1:
        return
    rows = np.arange(y0, y1, dtype=np.float64) + 0.5
    left = np.full(len(rows), np.inf)
    right = np.full(len(rows), -np.inf)
    for k in range(len(v)):
        (xa, ya), (xb, yb) = v[k, :2], v[(k + 1) % len(v), :2]
        if ya == yb:
            continue
        t = (rows - ya) / (yb - ya)
        ok = (t >= 0) & (t <= 1)
        xi = xa + t * (xb - xa)
        left = np.where(ok, np.minimum(left, xi), left)
        right = np.where(ok, np.maximum(right, xi), right)
    c0 = np.maximum(np.ceil(left - 0.5), x0)
    c1 = np.minimum(np.floor(right - 0.5), x1 - 1)
    n = np.where(np.isfinite(c0) & np.isfinite(c1), c1 - c0 + 1, 0).clip(min=0).astype(np.int64)
    total = int(n.sum())
    if not total:
        return
    ys = np.repeat(np.arange(y0, y1, dtype=np.int64), n)
    first = np.repeat(np.where(np.isfinite(c0), c0, 0).astype(np.int64), n)
    xs = first + np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(n) - n, n)
    depth = (plane[0] * (xs + 0.5) + plane[1] * (ys + 0.5) + plane[2]).astype(np.float32)
    pix = ys * w + xs
    flat = zbuf.reshape(-1)
    win = depth > flat[pix]
    pix = pix[win]
    flat[pix] = depth[win]
    for buf, val in zip(bufs, values, strict=True):
        buf.reshape(-1)[pix] = val


def render(solids: Sequence[Solid], camera: Camera, size: tuple[int, int], *, ss: int = 3,
           thick: float = 2.0, thin: float = 1.1) -> Raster:
    """Return the line art of ``solids`` seen by ``camera`` on a ``size`` (w, h) canvas.

    ``thick`` and ``thin`` are the outline and crease widths in output pixels.
    """
    w, h = size[0] * ss, size[1] * ss
    zbuf = np.full((h, w), -np.inf, dtype=np.float32)
    gbuf = np.full((h, w), -1, dtype=np.int32)
    ibuf = np.full((h, w), NOTHING, dtype=np.int32)
    tbuf = np.full((h, w), 255, dtype=np.uint8)
    _rasterise(_faces(solids, camera, ss), (w, h), zbuf, (gbuf, ibuf, tbuf))

    # Only the drawn part of the canvas (and a margin for the outlines) needs line finding.
    rows, cols = np.nonzero(np.isfinite(zbuf).any(axis=1))[0], np.nonzero(np.isfinite(zbuf).any(axis=0))[0]
    grey = tbuf
    if len(rows):
        m = 2 * ss + 2
        r0, r1 = max(0, rows[0] - m), min(h, rows[-1] + m + 1)
        c0, c1 = max(0, cols[0] - m), min(w, cols[-1] + m + 1)
        ink = _lines(zbuf[r0:r1, c0:c1], gbuf[r0:r1, c0:c1], ibuf[r0:r1, c0:c1], camera.scale * ss,
                     max(1, round(thick * ss) - 1), max(1, round(thin * ss) - 1))
        grey[r0:r1, c0:c1][ink] = 0
    return Raster(grey, ibuf, _own_coverage(solids, camera, size), ss)


def _lines(zbuf: NDArray[np.float32], gbuf: NDArray[np.int32], ibuf: NDArray[np.int32], px_per_mm: float,
           kt: int, kn: int) -> NDArray[np.bool_]:
    """Return where ink goes: outlines ``kt`` wide where the instance changes or a surface folds behind
    itself, creases ``kn`` wide where the surface group changes inside one part."""
    jump = 12.0 / max(px_per_mm, 1e-6)  # depth (mm) between neighbours that is a fold, not a slope
    drawn = np.isfinite(zbuf)
    z = np.where(drawn, zbuf, 0.0)
    outline = np.zeros(zbuf.shape, dtype=bool)
    crease = np.zeros(zbuf.shape, dtype=bool)
    for axis in (0, 1):
        a = (slice(None), slice(None, -1)) if axis == 1 else (slice(None, -1), slice(None))
        b = (slice(None), slice(1, None)) if axis == 1 else (slice(1, None), slice(None))
        other_inst = ibuf[a] != ibuf[b]
        other_group = gbuf[a] != gbuf[b]
        fold = drawn[a] & drawn[b] & ~other_group & (np.abs(z[a] - z[b]) > jump)
        sil = other_inst | fold
        inner = other_group & ~other_inst
        for sl in (a, b):
            outline[sl] |= sil
            crease[sl] |= inner
    return dilate(outline, kt) | dilate(crease, kn)


def _own_coverage(solids: Sequence[Solid], camera: Camera, size: tuple[int, int]) -> dict[int, int]:
    """Return, per part instance, the output pixels its faces cover as if nothing were in front and the
    canvas had no edge (a part half out of the picture shows half of itself)."""
    projected: dict[int, list[tuple[NDArray[np.float64], Mesh]]] = {}
    for solid in solids:
        if solid.instance >= 0 and solid.mesh.faces:
            projected.setdefault(solid.instance, []).append((camera.project(solid.mesh.vertices), solid.mesh))
    out: dict[int, int] = {}
    for inst, items in projected.items():
        allp = np.concatenate([p for p, _ in items])
        x0, y0 = np.floor(allp[:, 0].min()), np.floor(allp[:, 1].min())
        w = int(np.ceil(allp[:, 0].max() - x0)) + 2
        h = int(np.ceil(allp[:, 1].max() - y0)) + 2
        img = Image.new("1", (w, h), 0)
        draw = ImageDraw.Draw(img)
        for p, mesh in items:
            for face in mesh.faces:
                draw.polygon([(float(p[i, 0] - x0), float(p[i, 1] - y0)) for i in face], fill=1)
        out[inst] = int(np.count_nonzero(np.asarray(img)))
    return out


def visible_boxes(raster: Raster, pad: float) -> dict[int, tuple[tuple[float, float, float, float], int]]:
    """Return, per instance that shows, its visible box in output pixels (grown by ``pad`` for its
    outline) and its visible area in output pixels (read at one sample per output pixel)."""
    ss = raster.ss
    ids = raster.ids[ss // 2::ss, ss // 2::ss]
    h, w = ids.shape
    found = np.bincount(np.maximum(ids.reshape(-1) + 1, 0).astype(np.int64))
    out: dict[int, tuple[tuple[float, float, float, float], int]] = {}
    for k in np.nonzero(found)[0]:
        inst = int(k) - 1
        if inst < 0:
            continue
        mask = ids == inst
        rows, cols = np.nonzero(mask.any(axis=1))[0], np.nonzero(mask.any(axis=0))[0]
        box = (max(0.0, cols[0] - pad), max(0.0, rows[0] - pad), min(float(w), cols[-1] + 1 + pad),
               min(float(h), rows[-1] + 1 + pad))
        out[inst] = (box, int(found[k]))
    return out


def to_image(grey: NDArray[np.uint8], ss: int) -> Image.Image:
    """Return the ``ss``-times image ``grey`` downsampled to output resolution (a box filter)."""
    img = Image.fromarray(grey)
    return img.reduce(ss) if ss > 1 else img
