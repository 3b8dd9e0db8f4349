"""A product's 3D description for simulation: ``geometry.yaml`` (schema ``atsg-geometry/1``).

    schema: atsg-geometry/1
    product: office-chair
    scale: 0.3                  # a pseudo model: every length below is multiplied by this (the paper's
                                # printed chair is small enough for a UR3e)
    parts:                      # each part type's shape in its own frame, metres
      seat:
        - {mesh: meshes/seat-0.obj}                      # collided as the convex hull of its vertices
        - {box: [0.2, 0.1, 0.05], pos: [0, 0, 0.05]}     # half extents
      screw:
        - {cylinder: [0.004, 0.014], pos: [0, 0, -0.014], quat: [1, 0, 0, 0]}   # radius, half length
        - {capsule: [0.004, 0.01]}                       # radius, half length
    slots:                      # every instance's place in the finished product (the root's frame)
      - {id: base.0, type: base, pos: [0, 0, 0], quat: [1, 0, 0, 0], axis: [0, 0, 1], parent: null,
         build: [1, 0, 0, 0]}   # build: the orientation its assembly is built in (a root's, optional)
      - {id: seat.0, type: seat, pos: [0, 0, 0.41], quat: [1, 0, 0, 0], axis: [0, 0, 1], parent: base.0}
    mates: [[base.0, caster.0]]  # slots whose shapes may overlap in the finished product (a stem in its socket)

``axis`` is the direction (product frame) a part comes from, out of its slot: it is inserted along
``-axis``. ``parent`` is the slot at the root of the assembly it is joined onto. :func:`parse_geometry`
validates a loaded mapping (meshes already read into vertices by the caller) and applies ``scale``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import InputError
from ..validation import describe
from .robot import Array

SCHEMA = "atsg-geometry/1"
Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]  # w, x, y, z (MuJoCo's order)


class GeometryError(InputError):
    """A geometry.yaml that breaks its schema, or does not fit the ATSG it is used with."""


@dataclass(frozen=True, slots=True)
class Shape:
    """One convex piece of a part, in the part's frame: ``kind`` box (half extents), cylinder or capsule
    (radius, half length, along z), sphere (radius) or mesh (``vertices``, collided as their hull)."""

    kind: str
    size: tuple[float, ...]
    pos: Vec3 = (0.0, 0.0, 0.0)
    quat: Quat = (1.0, 0.0, 0.0, 0.0)
    vertices: tuple[Vec3, ...] = ()
    source: str = ""  # the mesh file, as geometry.yaml names it


@dataclass(frozen=True, slots=True)
class Slot:
    id: str
    type: str
    pos: Vec3
    quat: Quat
    axis: Vec3
    parent: str | None = None
    build: Quat | None = None

    @property
    def matrix(self) -> Array:
        return matrix(self.pos, self.quat)


@dataclass(frozen=True, slots=True)
class Geometry:
    product: str
    scale: float
    parts: Mapping[str, tuple[Shape, ...]]
    slots: tuple[Slot, ...]
    mates: frozenset[frozenset[str]] = frozenset()

    def slot(self, slot_id: str) -> Slot:
        for s in self.slots:
            if s.id == slot_id:
                return s
        raise KeyError(slot_id)

    def extent(self, part: str) -> tuple[Array, Array]:
        """Return the (low, high) corners of the box around part type ``part``'s shapes, in its frame."""
        points = [corner for shape in self.parts[part] for corner in shape_points(shape)]
        arr = np.array(points)
        return arr.min(axis=0), arr.max(axis=0)


# --- rigid transforms ------------------------------------------------------------------------------

def quat_to_matrix(q: Quat | Array) -> Array:
    w, x, y, z = (float(v) for v in q)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(r: Array) -> Quat:
    """Return the unit quaternion (w, x, y, z, w >= 0) of rotation matrix ``r``."""
    tr = float(r[0, 0] + r[1, 1] + r[2, 2])
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = (0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s)
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        q = ((r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s)
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        q = ((r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s)
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        q = ((r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s)
    sign = -1.0 if q[0] < 0 else 1.0
    w, x, y, z = (float(v) * sign for v in q)
    return (w, x, y, z)


def matrix(pos: Vec3 | Array, quat: Quat | Array) -> Array:
    """Return the 4x4 pose of position ``pos`` and quaternion ``quat``."""
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix(quat)
    m[:3, 3] = np.asarray(pos, dtype=float)
    return m


def shape_points(shape: Shape) -> list[Array]:
    """Return points whose box bounds ``shape`` in the part's frame (its box corners, or its vertices)."""
    m = matrix(shape.pos, shape.quat)
    if shape.kind == "mesh":
        local = np.array(shape.vertices)
    else:
        if shape.kind == "box":
            h = np.array(shape.size)
        elif shape.kind == "sphere":
            h = np.full(3, shape.size[0])
        else:  # cylinder, capsule: along z
            r, half = shape.size
            h = np.array([r, r, half + (r if shape.kind == "capsule" else 0.0)])
        local = np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return list(local @ m[:3, :3].T + m[:3, 3])


# --- schema ---------------------------------------------------------------------------------------

class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


_SIZES = {"box": 3, "cylinder": 2, "capsule": 2, "sphere": 1}


class _Shape(_Strict):
    box: tuple[float, float, float] | None = None
    cylinder: tuple[float, float] | None = None
    capsule: tuple[float, float] | None = None
    sphere: tuple[float] | None = None
    mesh: str | None = None
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)


class _Slot(_Strict):
    id: str = Field(min_length=1)
    type: str = Field(min_length=1)
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    parent: str | None = None
    build: tuple[float, float, float, float] | None = None


class _Geometry(_Strict):
    schema_: str = Field(alias="schema")
    product: str = Field(min_length=1)
    scale: float = Field(default=1.0, gt=0.0, le=100.0)
    parts: dict[str, list[_Shape]] = Field(min_length=1)
    slots: list[_Slot] = Field(min_length=1)
    mates: list[tuple[str, str]] = []


def _unit(v: tuple[float, ...], where: str) -> tuple[float, ...]:
    n = math.sqrt(sum(x * x for x in v))
    if n < 1e-12:
        raise GeometryError(f"{where}: a zero vector")
    return tuple(x / n for x in v)


def _quat(v: tuple[float, float, float, float], where: str) -> Quat:
    w, x, y, z = _unit(v, where)
    return (w, x, y, z)


def _vec(v: tuple[float, float, float], where: str) -> Vec3:
    x, y, z = _unit(v, where)
    return (x, y, z)


def parse_geometry(data: object, mesh: Callable[[str], tuple[Vec3, ...]]) -> Geometry:
    """Validate a loaded geometry.yaml and return the :class:`Geometry`, every length times ``scale``.

    ``mesh(name)`` returns the vertices of a mesh file the geometry names (the caller reads files).
    Raises :class:`GeometryError` naming the key: a shape that is not exactly one kind, a slot of an
    unknown type, two slots of one id, a parent or mate that names no slot.
    """
    try:
        raw = _Geometry.model_validate(data)
    except ValidationError as exc:
        raise GeometryError(describe(exc)) from None
    if raw.schema_ != SCHEMA:
        raise GeometryError(f"schema: {raw.schema_!r}; this atsg reads {SCHEMA!r}")
    k = raw.scale
    parts: dict[str, tuple[Shape, ...]] = {}
    for name, shapes in raw.parts.items():
        out: list[Shape] = []
        for i, s in enumerate(shapes):
            where = f"parts.{name}.{i}"
            given = [kind for kind in (*_SIZES, "mesh") if getattr(s, kind) is not None]
            if len(given) != 1:
                raise GeometryError(f"{where}: give exactly one of box, cylinder, capsule, sphere, mesh")
            kind = given[0]
            pos = (s.pos[0] * k, s.pos[1] * k, s.pos[2] * k)
            quat = _quat(s.quat, f"{where}.quat")
            if kind == "mesh":
                assert s.mesh is not None
                verts = tuple((x * k, y * k, z * k) for x, y, z in mesh(s.mesh))
                if len(verts) < 4:
                    raise GeometryError(f"{where}.mesh: {s.mesh} has {len(verts)} vertices; a hull needs 4")
                out.append(Shape("mesh", (), pos, quat, verts, s.mesh))
            else:
                size = tuple(float(x) * k for x in getattr(s, kind))
                if any(x <= 0 for x in size):
                    raise GeometryError(f"{where}.{kind}: sizes must be > 0")
                out.append(Shape(kind, size, pos, quat))
        if not out:
            raise GeometryError(f"parts.{name}: no shape")
        parts[name] = tuple(out)
    slots: list[Slot] = []
    ids: set[str] = set()
    for i, r in enumerate(raw.slots):
        where = f"slots.{i}"
        if r.type not in parts:
            raise GeometryError(f"{where}.type: {r.type!r} has no shape under parts")
        if r.id in ids:
            raise GeometryError(f"{where}.id: two slots are named {r.id!r}")
        ids.add(r.id)
        build = None if r.build is None else _quat(r.build, f"{where}.build")
        slots.append(Slot(r.id, r.type, (r.pos[0] * k, r.pos[1] * k, r.pos[2] * k), _quat(r.quat, f"{where}.quat"),
                          _vec(r.axis, f"{where}.axis"), r.parent, build))
    for i, slot in enumerate(slots):
        if slot.parent is not None and slot.parent not in ids:
            raise GeometryError(f"slots.{i}.parent: no slot {slot.parent!r}")
    for i, (a, b) in enumerate(raw.mates):
        for x in (a, b):
            if x not in ids:
                raise GeometryError(f"mates.{i}: no slot {x!r}")
    mates = frozenset(frozenset((a, b)) for a, b in raw.mates)
    return Geometry(raw.product, k, parts, tuple(slots), mates)


def _r(v: Any) -> list[float]:
    return [round(float(x), 6) for x in v]


def dump_geometry(geometry: Geometry) -> dict[str, Any]:
    """Return geometry.yaml's value for ``geometry`` (lengths divided back by its scale)."""
    k = geometry.scale
    parts: dict[str, list[dict[str, Any]]] = {}
    for name, shapes in geometry.parts.items():
        rows: list[dict[str, Any]] = []
        for s in shapes:
            row: dict[str, Any] = {"mesh": s.source} if s.kind == "mesh" else {s.kind: _r(x / k for x in s.size)}
            if any(s.pos):
                row["pos"] = _r(x / k for x in s.pos)
            if s.quat != (1.0, 0.0, 0.0, 0.0):
                row["quat"] = _r(s.quat)
            rows.append(row)
        parts[name] = rows
    slots = []
    for slot in geometry.slots:
        row = {"id": slot.id, "type": slot.type, "pos": _r(x / k for x in slot.pos), "quat": _r(slot.quat),
               "axis": _r(slot.axis), "parent": slot.parent}
        if slot.build is not None:
            row["build"] = _r(slot.build)
        slots.append(row)
    mates = sorted(sorted(m) for m in geometry.mates)
    return {"schema": SCHEMA, "product": geometry.product, "scale": k, "parts": parts, "slots": slots,
            "mates": mates}
