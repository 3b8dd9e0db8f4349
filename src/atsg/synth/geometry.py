"""Meshes and rigid transforms: the small amount of 3D algebra the line-art renderer needs.

A :class:`Mesh` is a set of convex planar faces. Each face belongs to a **surface group**: the
renderer draws a line wherever the visible group changes, so a box has one group per face (its
creases are drawn) and a cylinder one group for its whole side (only its silhouette is drawn).
Units are millimetres, z is up.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Vec3 = tuple[float, float, float]

WHITE = 255


@dataclass(frozen=True, slots=True, eq=False)
class Mesh:
    """Vertices ``(N, 3)`` and convex faces (vertex index tuples), one group and one tone per face.

    ``groups`` are local to the mesh (the renderer makes them unique in a scene); ``tones`` are the
    grey level a face is filled with (255 = white paper, the usual for line art).
    """

    vertices: Array
    faces: tuple[tuple[int, ...], ...]
    groups: tuple[int, ...]
    tones: tuple[int, ...]

    @property
    def group_count(self) -> int:
        return max(self.groups, default=-1) + 1

    def transformed(self, matrix: Array) -> Mesh:
        """Return the mesh moved by the 4x4 rigid transform ``matrix``."""
        v = self.vertices @ matrix[:3, :3].T + matrix[:3, 3]
        return Mesh(v, self.faces, self.groups, self.tones)

    def toned(self, tone: int) -> Mesh:
        """Return the mesh with every face filled with grey ``tone``."""
        return Mesh(self.vertices, self.faces, self.groups, (tone,) * len(self.faces))


def merge(meshes: Iterable[Mesh]) -> Mesh:
    """Return one mesh holding all of ``meshes``, their groups kept apart."""
    verts: list[Array] = []
    faces: list[tuple[int, ...]] = []
    groups: list[int] = []
    tones: list[int] = []
    v0 = g0 = 0
    for m in meshes:
        verts.append(m.vertices)
        faces.extend(tuple(i + v0 for i in f) for f in m.faces)
        groups.extend(g + g0 for g in m.groups)
        tones.extend(m.tones)
        v0 += len(m.vertices)
        g0 += m.group_count
    if not verts:
        return Mesh(np.zeros((0, 3)), (), (), ())
    return Mesh(np.concatenate(verts), tuple(faces), tuple(groups), tuple(tones))


def rotation(rx: float, ry: float, rz: float) -> Array:
    """Return the 3x3 rotation by ``rx`` about x, then ``ry`` about y, then ``rz`` about z (degrees)."""
    ax, ay, az = (math.radians(a) for a in (rx, ry, rz))
    cx, sx, cy, sy, cz, sz = math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay), math.cos(az), math.sin(az)
    mx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]], dtype=float)
    my = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]], dtype=float)
    mz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]], dtype=float)
    return np.asarray(mz @ my @ mx, dtype=float)


def pose(at: Sequence[float] = (0.0, 0.0, 0.0), rot: Sequence[float] = (0.0, 0.0, 0.0)) -> Array:
    """Return the 4x4 transform that rotates by ``rot`` (degrees, x then y then z), then moves to ``at``."""
    m = np.eye(4)
    m[:3, :3] = rotation(float(rot[0]), float(rot[1]), float(rot[2]))
    m[:3, 3] = np.asarray(at, dtype=float)
    return m


def translation(offset: Sequence[float]) -> Array:
    """Return the 4x4 transform that moves by ``offset``."""
    m = np.eye(4)
    m[:3, 3] = np.asarray(offset, dtype=float)
    return m


def apply(matrix: Array, point: Sequence[float]) -> Array:
    """Return ``point`` moved by the 4x4 transform ``matrix``."""
    return np.asarray(matrix[:3, :3] @ np.asarray(point, dtype=float) + matrix[:3, 3], dtype=float)


def _turns(directions: Array, threshold_deg: float, closed: bool) -> list[int]:
    """Return a group index per direction, starting a new group where consecutive directions turn
    by more than ``threshold_deg``; on a closed loop the last run joins the first when no turn parts them."""
    n = len(directions)
    if n == 0:
        return []
    cos_t = math.cos(math.radians(threshold_deg))
    out = [0]
    for i in range(1, n):
        a, b = directions[i - 1], directions[i]
        turn = float(np.dot(a, b)) < cos_t * float(np.linalg.norm(a) * np.linalg.norm(b))
        out.append(out[-1] + 1 if turn else out[-1])
    if closed and out[-1] != 0:
        a, b = directions[-1], directions[0]
        if float(np.dot(a, b)) >= cos_t * float(np.linalg.norm(a) * np.linalg.norm(b)):
            last = out[-1]
            out = [0 if g == last else g for g in out]
    return out


def lathe(profile: Sequence[tuple[float, float]], segments: int = 32, *, closed: bool = False,
          facets: bool = False, crease: float = 28.0, band_groups: Sequence[int] | None = None) -> Mesh:
    """Return the solid made by turning the ``(radius, z)`` polyline ``profile`` about the z axis.

    An open profile is closed onto the axis at both ends (flat caps). Bands whose profile turns by more
    than ``crease`` degrees get their own group (a line is drawn between them); ``facets`` gives each
    angular facet its own group too (a hex head drawn with its edges). ``band_groups`` sets the group
    of each band of an already closed profile by hand.
    """
    pts = [(max(0.0, float(r)), float(z)) for r, z in profile]
    if not closed:
        if pts[0][0] > 0:
            pts.insert(0, (0.0, pts[0][1]))
        if pts[-1][0] > 0:
            pts.append((0.0, pts[-1][1]))
    else:
        if pts[0] != pts[-1]:
            pts.append(pts[0])
    prof = np.asarray(pts, dtype=float)
    dirs = np.diff(prof, axis=0)
    band_group = list(band_groups) if band_groups is not None else _turns(dirs, crease, closed)
    angles = np.linspace(0.0, 2 * math.pi, segments, endpoint=False) + math.pi / segments
    ring = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    verts: list[tuple[float, float, float]] = []
    index: dict[tuple[int, int], int] = {}
    axis_index: dict[int, int] = {}

    def vid(k: int, j: int) -> int:
        r, z = prof[k]
        if r == 0.0:
            if k not in axis_index:
                axis_index[k] = len(verts)
                verts.append((0.0, 0.0, float(z)))
            return axis_index[k]
        key = (k, j % segments)
        if key not in index:
            index[key] = len(verts)
            verts.append((float(r * ring[j % segments][0]), float(r * ring[j % segments][1]), float(z)))
        return index[key]

    faces: list[tuple[int, ...]] = []
    groups: list[int] = []
    n_bands = len(prof) - 1
    for k in range(n_bands):
        (r0, z0), (r1, z1) = prof[k], prof[k + 1]
        if r0 == 0.0 and r1 == 0.0:
            continue
        flat = abs(z1 - z0) < 1e-9
        if flat and (r0 == 0.0 or r1 == 0.0):
            # A cap: one polygon, so no fan edges exist to be drawn.
            ks = k + 1 if r0 == 0.0 else k
            cap = [vid(ks, j) for j in range(segments)]
            faces.append(tuple(cap))
            groups.append(band_group[k] * (segments + 1))
            continue
        for j in range(segments):
            quad = [vid(k, j), vid(k, j + 1), vid(k + 1, j + 1), vid(k + 1, j)]
            face = tuple(dict.fromkeys(quad))  # a band touching the axis gives triangles
            if len(face) < 3:
                continue
            faces.append(face)
            g = band_group[k] * (segments + 1)
            groups.append(g + 1 + j if facets and not flat else g)
    # Renumber groups densely.
    dense = {g: i for i, g in enumerate(dict.fromkeys(groups))}
    return Mesh(np.asarray(verts, dtype=float), tuple(faces), tuple(dense[g] for g in groups),
                (WHITE,) * len(faces))


def prism(polygon: Sequence[tuple[float, float]], height: float, *, crease: float = 28.0) -> Mesh:
    """Return the convex ``polygon`` (x, y, counter-clockwise) extruded from z=0 to ``height``."""
    return loft([(polygon, 0.0), (polygon, height)], crease=crease)


def loft(sections: Sequence[tuple[Sequence[tuple[float, float]], float]], *, crease: float = 28.0) -> Mesh:
    """Return the solid through convex horizontal ``sections`` ``(polygon, z)`` (same vertex count each),
    capped at both ends. Side faces are grouped so that rounded corners and gentle bevels draw no lines."""
    m = len(sections[0][0])
    verts = [(float(x), float(y), float(z)) for poly, z in sections for x, y in poly]
    faces: list[tuple[int, ...]] = []
    groups: list[int] = []
    poly0 = np.asarray(sections[0][0], dtype=float)
    around = np.roll(poly0, -1, axis=0) - poly0
    col_group = _turns(around, crease, True)
    zs = np.asarray([z for _, z in sections], dtype=float)
    rs = np.asarray([np.mean(np.linalg.norm(np.asarray(p, dtype=float) - poly0.mean(axis=0), axis=1))
                     for p, _ in sections])
    vertical = np.stack([np.diff(rs), np.diff(zs)], axis=1)
    row_group = _turns(vertical, crease, False)
    ncols = max(col_group) + 1
    faces.append(tuple(range(m - 1, -1, -1)))
    groups.append(0)
    for s in range(len(sections) - 1):
        for j in range(m):
            a, b = s * m + j, s * m + (j + 1) % m
            faces.append((a, b, b + m, a + m))
            groups.append(1 + row_group[s] * ncols + col_group[j])
    top = (len(sections) - 1) * m
    faces.append(tuple(range(top, top + m)))
    groups.append(1 + (max(row_group) + 1) * ncols)
    dense = {g: i for i, g in enumerate(dict.fromkeys(groups))}
    return Mesh(np.asarray(verts, dtype=float), tuple(faces), tuple(dense[g] for g in groups),
                (WHITE,) * len(faces))


def hexahedron(corners: Sequence[Vec3]) -> Mesh:
    """Return the solid with 8 ``corners`` (bottom 4 counter-clockwise, then top 4), one group per face."""
    faces = ((3, 2, 1, 0), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))
    return Mesh(np.asarray(corners, dtype=float), faces, tuple(range(6)), (WHITE,) * 6)


def rounded_rect(w: float, d: float, radius: float, steps: int | None = None) -> list[tuple[float, float]]:
    """Return a counter-clockwise rounded rectangle ``w`` x ``d`` centred at the origin (``steps`` segments
    per corner; by default more for larger corners, so that they look round on paper)."""
    r = max(0.0, min(radius, w / 2 - 1e-6, d / 2 - 1e-6))
    steps = steps or (3 if r < 15 else 6 if r < 60 else 9)
    if r <= 0:
        return [(-w / 2, -d / 2), (w / 2, -d / 2), (w / 2, d / 2), (-w / 2, d / 2)]
    pts: list[tuple[float, float]] = []
    for cx, cy, a0 in ((w / 2 - r, -d / 2 + r, -90.0), (w / 2 - r, d / 2 - r, 0.0),
                       (-w / 2 + r, d / 2 - r, 90.0), (-w / 2 + r, -d / 2 + r, 180.0)):
        for i in range(steps + 1):
            a = math.radians(a0 + 90.0 * i / steps)
            pts.append((cx + r * math.cos(a), cy + r * math.sin(a)))
    return pts
