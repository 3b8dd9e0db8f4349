"""A synth product's 3D description -> its ``geometry.yaml`` and meshes (what ``atsg synth`` writes).

The steps are walked as :func:`atsg.synth.scene.play` walks them, but in each assembly's own frame: every
instance ends with its pose in the finished product's root frame (its slot), the root of the assembly it
was joined onto (``parent``), and the direction it came from (``axis``: its ``explode`` and ``backoff``).
Each assembly that is a step's main is built in that step's ``pose`` (``build``: screws that the manual
drives in from above with the seat upside down are driven so in the cell too). Every connected piece of
every primitive of a part (but drawn holes) becomes one mesh, collided as its convex hull: a convex
decomposition by construction (a star base is its hub and five legs, not one disc).
Products are in millimetres; lengths are written in metres, with ``scale`` chosen so that the product's
largest extent is at most :data:`REACH_EXTENT` (a pseudo model a UR3e can handle, as the paper printed) and
every part that waits on a tray fits :data:`TRAY_FIT` as it lies there (in the orientation it is joined in:
a rack's post lies along x, a ring lies flat).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..io.guard import file_name
from ..synth.geometry import Mesh, merge, pose
from ..synth.product import Item, Product
from ..synth.scene import copy_targets, places
from ..synth.shapes import BUILDERS
from .geometry import Geometry, Shape, Slot, matrix_to_quat
from .robot import Array

MM = 0.001
REACH_EXTENT = 0.22  # metres: a product scaled to this sits between two UR3e arms with room for trays
# metres: a loose part's footprint (x, y in the cell) at most this, so that it fits the narrowest tray region
# of the bundled cells (0.21 x 0.095 m) with room to spare; the trays are rows along y, filled along x.
TRAY_FIT = (0.19, 0.09)
DECALS = frozenset({"hole"})
RINGS = frozenset({"torus"})  # collided as sectors: one hull would fill the ring's hole  # drawn marks, not material


@dataclass(slots=True)
class _Member:
    slot: str
    type: str
    pose: Array  # in its assembly root's frame, mm
    axis: Array
    parent: str | None


def _axis(item: Item, place: Array) -> Array:
    v = np.asarray(item.explode, dtype=float) + place[:3, :3] @ np.array([0.0, 0.0, item.backoff])
    n = float(np.linalg.norm(v))
    return np.asarray(v / n if n > 1e-9 else place[:3, :3] @ np.array([0.0, 0.0, 1.0]), dtype=float)


def _walk(product: Product) -> tuple[list[_Member], dict[str, Array]]:
    live: list[list[_Member]] = []
    counts: dict[str, int] = {}
    builds: dict[str, Array] = {}

    def new(kind: str, at: Array, axis: Array, parent: str | None) -> _Member:
        counts[kind] = counts.get(kind, 0) + 1
        return _Member(f"{kind}.{counts[kind] - 1}", kind, at, axis, parent)

    for step in product.steps:
        main = next((a for a in reversed(live) if a[0].type == step.main), None)
        fresh = main is None
        if main is None:
            main = [new(step.main, np.eye(4), np.array([0.0, 0.0, 1.0]), None)]
            live.append(main)
        root = main[0].slot
        builds.setdefault(root, pose(rot=step.pose)[:3, :3])
        drawn = len(main)
        for item in step.add:
            if item.assembly is not None:
                other = next(a for a in reversed(live) if a[0].type == item.assembly and a is not main)
                place = places(item)[0]
                axis = _axis(item, place)
                for m in other:
                    m.pose = place @ m.pose
                    m.axis = place[:3, :3] @ m.axis
                other[0].axis, other[0].parent = axis, root
                main.extend(other)
                live.remove(other)
                continue
            assert item.part is not None
            for place in places(item):
                main.append(new(item.part, place, _axis(item, place), root))
        live.remove(main)
        live.append(main)
        if step.repeat > 1:
            _repeat(step.repeat, fresh, main, main[drawn:], live, new, builds, pose(rot=step.pose)[:3, :3])
    return live[-1], builds


def _repeat(n: int, fresh: bool, main: list[_Member], added: list[_Member], live: list[list[_Member]],
            new: Callable[[str, Array, Array, str | None], _Member], builds: dict[str, Array], build: Array) -> None:
    """Do a step marked "``n``x" again ``n - 1`` times, as :func:`atsg.synth.scene.play` does (and the method
    reads the mark): (a) a main new in the step is built again, each copy an assembly of its own; (b) with
    ``n`` live assemblies of the main's type, the step is done on each other one, the most recent first;
    (c) otherwise the ``added`` parts join the same main again, each copy turned a further 360/n degrees
    about its z axis ("the other side"). Every copy's parts get slots of their own."""
    def built_again() -> list[_Member]:
        root = new(main[0].type, np.eye(4), np.array([0.0, 0.0, 1.0]), None)
        builds.setdefault(root.slot, build)
        return [root]

    same = [a for a in reversed(live) if a[0].type == main[0].type and a is not main]
    for target, turn in copy_targets(n, fresh, main, live, same, built_again):
        for m in added:
            target.append(new(m.type, turn @ m.pose, turn[:3, :3] @ m.axis, target[0].slot))


def components(mesh: Mesh) -> list[Array]:
    """Return the vertices of each connected piece of ``mesh`` (faces that share no vertex part them):
    a star's hub and each of its legs, collided each as its own hull."""
    parent = list(range(len(mesh.vertices)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for face in mesh.faces:
        for a, b in itertools.pairwise(face):
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[ra] = rb
    groups: dict[int, list[int]] = {}
    used = {i for face in mesh.faces for i in face}
    for i in sorted(used):
        groups.setdefault(find(i), []).append(i)
    return [mesh.vertices[idx] for idx in groups.values() if len(idx) >= 4]


def sectors(vertices: Array, n: int = 12) -> list[Array]:
    """Return the vertices of ``n`` equal sectors about z of a ring (a torus): each collided as its hull, so
    that what passes through the ring (a stool's legs) does not meet a solid disc."""
    angle = np.mod(np.arctan2(vertices[:, 1], vertices[:, 0]), 2 * np.pi)
    angle[angle > 2 * np.pi - 1e-6] = 0.0
    step = 2 * np.pi / n
    out = []
    for k in range(n):
        inside = (angle >= k * step - 1e-6) & (angle <= (k + 1) * step + 1e-6)
        if k == n - 1:
            inside |= angle <= 1e-6  # the last sector closes onto the first
        out.append(vertices[inside])
    return [v for v in out if len(v) >= 4]


def _meshes(product: Product) -> tuple[dict[str, tuple[Shape, ...]], dict[str, str]]:
    parts: dict[str, tuple[Shape, ...]] = {}
    files: dict[str, str] = {}
    for name, spec in product.parts.items():
        shapes: list[Shape] = []
        for k, prim in enumerate(spec.shape):
            if prim.kind in DECALS:
                continue
            mesh = merge([m for m, _ in BUILDERS[prim.kind](**dict(prim.params))])
            at = pose(prim.at, prim.rot)
            pieces = sectors(mesh.vertices) if prim.kind in RINGS else components(mesh)
            for c, piece in enumerate(pieces):
                verts = np.unique(np.round((piece @ at[:3, :3].T + at[:3, 3]) * MM, 6), axis=0)
                path = f"meshes/{file_name(name, f'-{k}-{c}.obj')}"  # a part's name is no path (io.guard)
                files[path] = "".join(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in verts)
                points = tuple((float(x), float(y), float(z)) for x, y, z in verts)
                shapes.append(Shape("mesh", (), vertices=points, source=path))
        parts[name] = tuple(shapes)
    return parts, files


def _boxes(shapes: tuple[Shape, ...], at: Array) -> list[tuple[Array, Array]]:
    out = []
    for s in shapes:
        pts = np.array(s.vertices) @ at[:3, :3].T + at[:3, 3]
        out.append((pts.min(axis=0), pts.max(axis=0)))
    return out


def _overlap(la: Array, ha: Array, lb: Array, hb: Array, tol: float) -> bool:
    need = np.minimum(tol, np.minimum(ha - la, hb - lb) / 2)
    return bool(np.all(np.minimum(ha, hb) - np.maximum(la, lb) > need))


def _mates(members: list[_Member], parts: dict[str, tuple[Shape, ...]], tol: float) -> frozenset[frozenset[str]]:
    """Return the slot pairs whose pieces' boxes overlap by more than ``tol`` metres (or, along an axis where
    one piece is thinner than ``2 tol``, by more than half of it: a nail sunk in a panel's edge): a superset
    of the pairs whose hulls overlap (a box holds its hull), so the designed product never reads as colliding."""
    boxes = {}
    for m in members:
        at = m.pose.copy()
        at[:3, 3] *= MM
        boxes[m.slot] = _boxes(parts[m.type], at)
    out: set[frozenset[str]] = set()
    names = list(boxes)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if any(_overlap(la, ha, lb, hb, tol) for la, ha in boxes[a] for lb, hb in boxes[b]):
                out.add(frozenset((a, b)))
    return frozenset(out)


def product_geometry(product: Product) -> tuple[Geometry, dict[str, str]]:
    """Return the geometry of ``product`` (in metres, every length times its ``scale``, as read back) and
    its mesh files (relative path -> OBJ text, full size: the scale is geometry.yaml's)."""
    members, builds = _walk(product)
    parts, files = _meshes(product)
    slots = []
    for m in members:
        pos = m.pose[:3, 3] * MM
        build = builds.get(m.slot)
        slots.append(Slot(m.slot, m.type, (float(pos[0]), float(pos[1]), float(pos[2])),
                          matrix_to_quat(m.pose[:3, :3]), (float(m.axis[0]), float(m.axis[1]), float(m.axis[2])),
                          m.parent, None if build is None else matrix_to_quat(build)))
    corners: list[Array] = []
    for m in members:
        at = m.pose.copy()
        at[:3, 3] *= MM
        corners.extend(c for box in _boxes(parts[m.type], at) for c in box)
    extent = float((np.max(corners, axis=0) - np.min(corners, axis=0)).max())
    fit = min([REACH_EXTENT / extent, *_tray_fits(members, parts, builds)])
    scale = 1.0 if fit >= 1.0 else float(np.floor(fit * 100) / 100)
    mates = _mates(members, parts, tol=0.0005 / scale)
    return scaled(Geometry(product.name, scale, parts, tuple(slots), mates)), files


def _tray_fits(members: list[_Member], parts: dict[str, tuple[Shape, ...]], builds: dict[str, Array]) -> list[float]:
    """Return, per part that waits on a tray (one that roots no assembly), the largest scale at which its
    footprint fits :data:`TRAY_FIT`: it lies there as it is joined, its parent's build turning its pose."""
    roots = {m.parent for m in members} | {m.slot for m in members if m.parent is None}
    poses = {m.slot: m.pose for m in members}
    out = []
    for m in members:
        if m.slot in roots or m.parent is None:
            continue
        at = np.eye(4)
        at[:3, :3] = builds.get(m.parent, np.eye(3)) @ poses[m.parent][:3, :3].T @ m.pose[:3, :3]
        lows, highs = zip(*_boxes(parts[m.type], at), strict=True)
        size = np.max(highs, axis=0) - np.min(lows, axis=0)
        out += [TRAY_FIT[0] / max(float(size[0]), 1e-9), TRAY_FIT[1] / max(float(size[1]), 1e-9)]
    return out


def scaled(g: Geometry) -> Geometry:
    """Return ``g`` (lengths at full size) with every length times its scale, as :func:`parse_geometry` gives."""
    k = g.scale
    parts = {name: tuple(replace(s, size=tuple(x * k for x in s.size), pos=_times(s.pos, k),
                                 vertices=tuple(_times(v, k) for v in s.vertices)) for s in shapes)
             for name, shapes in g.parts.items()}
    slots = tuple(replace(s, pos=_times(s.pos, k)) for s in g.slots)
    return replace(g, parts=parts, slots=slots)


def _times(v: tuple[float, float, float], k: float) -> tuple[float, float, float]:
    return (v[0] * k, v[1] * k, v[2] * k)


def geometry_files(product: Product) -> dict[str, str]:
    """Return ``geometry.yaml`` and its mesh files for ``product``, by relative path."""
    import yaml

    from .geometry import dump_geometry

    geometry, files = product_geometry(product)
    text = ("# The product's 3D description for `atsg sim` (written by `atsg synth`): shapes in metres, each\n"
            "# mesh collided as its convex hull; slots are the instances' poses in the finished product.\n"
            + yaml.safe_dump(dump_geometry(geometry), sort_keys=False, default_flow_style=None, width=120))
    return {"geometry.yaml": text, **files}

