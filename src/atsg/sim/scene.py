"""The cell in 3D: the ``scene:`` block of a cell YAML, and where each part waits and each assembly is built.

    scene:
      robot: ur3e                   # a kinematic model of atsg.sim.robot.ROBOTS
      arms:                         # per arm of the cell: its base (metres, world) and heading (degrees about z)
        left:  {base: [0.0, 0.22, 0.0], yaw: 0, home: [0, -90, 90, -90, -90, 0]}   # home: joint degrees
      tool_changer:                 # where each arm's tool rack stands (it changes tools there)
        left: [-0.05, 0.42, 0.10]
      tools:                        # each tool's length from the flange to its tool centre point (metres)
        gripper: 0.10
        wrench: 0.11
      stations: [[0.25, -0.08, 0.09], [0.25, 0.08, 0.14]]  # fixture places: x, y and the height of the
                                    # pedestal holding the root part (fixture_height if not given); the
                                    # finished product's root at the first
      fixture_height: 0.12
      trays: {regions: [[[0.17, 0.16], [0.33, 0.26]]], height: 0.03, gap: 0.012}   # filled in turn

:func:`parse_scene` validates it against the cell. :func:`station_poses` gives every assembly a station
and :func:`layout` lays out the trays from the parts' sizes: each part waits in the orientation it is
joined in (a fastener a tool of :data:`DRIVERS` drives stands on its own axis instead, head up), resting on a
pad of the tray, packed by type (the largest first) in rows along y inside the regions in turn (a board
standing on its edge with room of half its height around it); regions too small are an error naming the part.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import CellError
from ..plan.cell import Cell
from ..validation import describe
from .geometry import Geometry
from .robot import ROBOTS, ArmModel, Array

EDGE = 0.01  # metres: a part thinner than this across the tray, and taller, stands on its edge
STANDS = 2.0  # a part taller than this many times its width stands upright (a leg), as a board on its edge
GRIP_REACH = 0.028  # metres from the tool centre to a gripper finger's outer face (mjcf: 0.027), and a margin
INNER = 0.03  # metres beyond an arm's inner limit (its d4 from the base axis: no wrist comes nearer pointing
# down) within which no part waits, so that a grasp has room round the part's centre
# the tools that hold a fastener along its own axis and drive it along it: turning it (a screw, a bolt, a
# cam lock) or striking it (a nail, which a hammer drives as a nailer does)
DRIVERS = frozenset({"wrench", "screwdriver", "driver", "hex_key", "hammer"})


@dataclass(frozen=True, slots=True)
class ArmPlace:
    name: str
    base: Array  # 4x4 world pose of the arm's base frame
    home: tuple[float, ...]  # radians
    changer: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Scene:
    robot: ArmModel
    arms: tuple[ArmPlace, ...]
    tools: Mapping[str, float]
    stations: tuple[tuple[float, float, float], ...]
    tray_regions: tuple[tuple[tuple[float, float], tuple[float, float]], ...]
    tray_height: float
    tray_gap: float

    def arm(self, name: str) -> ArmPlace:
        return next(a for a in self.arms if a.name == name)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _ArmPlace(_Strict):
    base: tuple[float, float, float]
    yaw: float = 0.0
    home: tuple[float, float, float, float, float, float] = (0.0, -90.0, 90.0, -90.0, -90.0, 0.0)


class _Trays(_Strict):
    regions: list[tuple[tuple[float, float], tuple[float, float]]] = Field(min_length=1)
    height: float = Field(default=0.04, ge=0.0)
    gap: float = Field(default=0.012, ge=0.0)


class _Scene(_Strict):
    robot: str = "ur3e"
    arms: dict[str, _ArmPlace] = Field(min_length=1)
    tool_changer: dict[str, tuple[float, float, float]]
    tools: dict[str, float] = Field(min_length=1)
    stations: list[tuple[float, float] | tuple[float, float, float]] = Field(min_length=1)
    fixture_height: float = Field(default=0.12, ge=0.0)
    trays: _Trays


def yaw_pose(at: Sequence[float], yaw_deg: float) -> Array:
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:3, 3] = at
    return m


def parse_scene(cell: Cell, data: Any) -> Scene:
    """Validate the ``scene:`` mapping of ``cell``; raise :class:`CellError` naming the key at fault (an arm
    of the cell without a place, a tool an arm carries without a length, an unknown robot)."""
    if data is None:
        raise CellError(f"scene: cell {cell.name!r} has no scene (the cell in 3D, which atsg sim needs)")
    try:
        raw = _Scene.model_validate(data)
    except ValidationError as exc:
        raise CellError(describe(exc, ("scene",))) from None
    if raw.robot not in ROBOTS:
        raise CellError(f"scene.robot: unknown robot {raw.robot!r} (known: {', '.join(ROBOTS)})")
    places: list[ArmPlace] = []
    for arm in cell.arms:
        if arm.name not in raw.arms:
            raise CellError(f"scene.arms: arm {arm.name!r} of the cell has no place")
        if arm.name not in raw.tool_changer:
            raise CellError(f"scene.tool_changer: arm {arm.name!r} has no tool rack")
        for tool in arm.tools:
            if tool not in raw.tools:
                raise CellError(f"scene.tools: arm {arm.name!r} carries {tool!r}, which has no length")
        p = raw.arms[arm.name]
        places.append(ArmPlace(arm.name, yaw_pose(p.base, p.yaw), tuple(math.radians(x) for x in p.home),
                               raw.tool_changer[arm.name]))
    for name in raw.arms:
        if name not in cell.arm_names:
            raise CellError(f"scene.arms.{name}: not an arm of cell {cell.name!r}")
    t = raw.trays
    stations = tuple((s[0], s[1], s[2] if len(s) == 3 else raw.fixture_height) for s in raw.stations)
    return Scene(ROBOTS[raw.robot], tuple(places), dict(raw.tools), stations, tuple(t.regions), t.height, t.gap)


@dataclass(frozen=True, slots=True)
class Tray:
    type: str
    low: tuple[float, float, float]  # the tray box's corners, world
    high: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Layout:
    """Where things are: each assembly root slot's station pose (world), each part instance's start pose
    (world, resting on its tray), and the trays."""

    stations: Mapping[str, Array]
    starts: Mapping[str, Array]  # by slot id of the instance that waits there
    trays: tuple[Tray, ...]


def station_poses(geometry: Geometry, scene: Scene) -> dict[str, Array]:
    """Return a world pose for each slot that roots an assembly: its build orientation, its lowest point
    on the fixture's pedestal, at a station of its own (the product's root at the first station)."""
    from .geometry import quat_to_matrix

    parents = {s.parent for s in geometry.slots}
    roots = [s for s in geometry.slots if s.parent is None]
    roots += [s for s in geometry.slots if s.parent is not None and s.id in parents]
    if len(roots) > len(scene.stations):
        raise CellError(f"scene.stations: {len(roots)} assemblies are built at once at most, the scene has "
                        f"{len(scene.stations)} stations")
    out: dict[str, Array] = {}
    for slot, (x, y, h) in zip(roots, scene.stations, strict=False):
        rot = quat_to_matrix(slot.build or (1.0, 0.0, 0.0, 0.0))
        m = np.eye(4)
        m[:3, :3] = rot
        low = min(float((rot @ c)[2]) for c in _corners(geometry, slot.type))
        m[:3, 3] = (x, y, h - low)
        out[slot.id] = m
    return out


def lowest(geometry: Geometry, sid: str, pose: Array) -> float:
    """Return the height of the lowest corner of slot ``sid``'s part at ``pose``: a root's pedestal top."""
    return min(float((pose @ np.array([*c, 1.0]))[2]) for c in _corners(geometry, geometry.slot(sid).type))


def target_poses(geometry: Geometry, stations: Mapping[str, Array]) -> dict[str, Array]:
    """Return each slot's world pose once joined: in the station of the assembly it is joined onto (its
    parent's), or its own station for the product's root."""
    out: dict[str, Array] = {}
    for s in geometry.slots:
        if s.parent is None:
            out[s.id] = stations[s.id]
        else:
            p = geometry.slot(s.parent)
            out[s.id] = stations[p.id] @ np.linalg.inv(p.matrix) @ s.matrix
    return out


def approach_axes(geometry: Geometry, stations: Mapping[str, Array]) -> dict[str, Array]:
    """Return each slot's ``axis`` in the world once joined (the direction it comes from, out of its slot, as
    the assembly it joins stands at its station); up for the product's root."""
    out = {}
    for s in geometry.slots:
        if s.parent is None:
            out[s.id] = np.array([0.0, 0.0, 1.0])
            continue
        p = geometry.slot(s.parent)
        out[s.id] = stations[p.id][:3, :3] @ p.matrix[:3, :3].T @ np.array(s.axis, dtype=float)
    return out


def stand_on_axis(rot: Array, axis: Array) -> Array:
    """Return ``rot`` turned (the least turn) so that ``axis`` (world, rotated with it) points up: a screw
    that comes along ``axis`` into its slot waits standing on its tip, its head up, where a driver coming
    down along it takes it."""
    a = axis / np.linalg.norm(axis)
    up = np.array([0.0, 0.0, 1.0])
    c = float(a @ up)
    v = np.cross(a, up)
    if np.linalg.norm(v) < 1e-9:
        return rot if c > 0 else np.diag([1.0, -1.0, -1.0]) @ rot
    k = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    turn = np.eye(3) + k + k @ k / (1.0 + c)
    return np.asarray(turn @ rot)


def _corners(geometry: Geometry, part: str) -> list[Array]:
    lo, hi = geometry.extent(part)
    return [np.array([a, b, c]) for a in (lo[0], hi[0]) for b in (lo[1], hi[1]) for c in (lo[2], hi[2])]


def resting(geometry: Geometry, stations: Mapping[str, Array], waiting: Sequence[str],
            driven: frozenset[str] = frozenset()) -> dict[str, Array]:
    """Return the orientation (3x3, world) each slot of ``waiting`` rests in on its tray: as it is joined
    with the assemblies at ``stations``, or, for ``driven`` types (a driver or wrench turns them about their
    axis), stood on that axis, head up, so that the tool holds them along it from the tray to the slot."""
    targets = target_poses(geometry, stations)
    axes = approach_axes(geometry, stations)
    return {sid: stand_on_axis(targets[sid][:3, :3], axes[sid]) if geometry.slot(sid).type in driven
            else targets[sid][:3, :3] for sid in waiting}


def layout(geometry: Geometry, scene: Scene, stations: Mapping[str, Array], rest: Mapping[str, Array],
           waiting: Sequence[str], gripped: frozenset[str] = frozenset()) -> Layout:
    """Lay out the trays: each slot in ``waiting`` gets a start pose in the orientation ``rest[slot]``
    (:func:`resting`), resting on a tray of its type; rows along y, types in the given order
    (``gripped``: the types a gripper picks, whose neighbours stay beyond its fingers).
    A part goes to the region being filled, else to the next one with room, else back to room left in an
    earlier one (a small part after a large one that moved on). Raises :class:`CellError` naming the part
    that fits nowhere."""
    regions = list(scene.tray_regions)
    gap, top = scene.tray_gap, scene.tray_height
    fill = [(r[0][0], r[0][1], 0.0) for r in regions]  # per region: column x, next y, column width
    current = 0
    starts: dict[str, Array] = {}
    trays: list[Tray] = []
    by_type: dict[str, list[str]] = {}
    for sid in waiting:
        by_type.setdefault(geometry.slot(sid).type, []).append(sid)

    def footprint(kind: str) -> float:
        lo, hi = geometry.extent(kind)
        return -float((hi[0] - lo[0]) * (hi[1] - lo[1]))

    inner = [(a.base[:2, 3], abs(scene.robot.d[3]) + INNER) for a in scene.arms]

    def fit(i: int, w: float, d: float) -> tuple[float, float, float] | None:
        (_, y0), (x1, y1) = regions[i]
        x, y, row = fill[i]
        while True:
            if y + d > y1:  # next row
                x, y, row = x + row + gap, y0, 0.0
            if x + w > x1 or y + d > y1:
                return None
            # no part within an arm's inner limit, where it cannot reach it: the row goes on beyond it
            beyond = [float(c[1]) + math.sqrt(r * r - dx * dx) for c, r in inner
                      if (dx := max(x - c[0], 0.0, c[0] - x - w)) < r
                      and math.hypot(dx, max(y - c[1], 0.0, c[1] - y - d)) < r]
            if not beyond:
                return (x, y, row)
            y = max(beyond) + 1e-6

    for kind in sorted(by_type, key=footprint):  # the largest first, while the rows are empty
        for sid in by_type[kind]:
            rot = rest[sid]
            pts = np.array([rot @ c for c in _corners(geometry, kind)])
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            # A board standing on its edge (a drawer side, a back panel) or a part standing upright (a leg) gets
            # room of half its height before and after its faces, so that the wrist of an arm picking a
            # neighbour clears it.
            # A small part a gripper picks (smaller than its open fingers) keeps its neighbours beyond them.
            # (A part upright that fits nowhere with that room waits without it.)
            w0, d0 = hi[0] - lo[0], hi[1] - lo[1]
            edge = min(w0, d0) < EDGE
            spot = None
            for upright in dict.fromkeys((edge or hi[2] - lo[2] > STANDS * max(w0, d0), edge)):
                room = max(0.0, (hi[2] - lo[2]) / 2 - gap) if upright else 0.0
                rx, ry = (room, 0.0) if w0 < d0 else (0.0, room)
                if kind in gripped and max(w0, d0) < 2 * GRIP_REACH:
                    rx, ry = max(rx, GRIP_REACH - gap - w0 / 2), max(ry, GRIP_REACH - gap - d0 / 2)
                w, d = w0 + 2 * rx, d0 + 2 * ry
                order = [*range(current, len(regions)), *range(current)]
                spot = next(((i, at) for i in order if (at := fit(i, w, d)) is not None), None)
                if spot is not None:
                    break
            if spot is None:
                raise CellError(f"scene.trays.regions: no room left for {sid} ({w:.3f} x {d:.3f} m) after "
                                f"{len(starts)} parts; make the region larger")
            i, (x, y, row) = spot
            current = max(current, i)
            m = np.eye(4)
            m[:3, :3] = rot
            m[:3, 3] = (x + rx - lo[0], y + ry - lo[1], top - lo[2])
            starts[sid] = m
            rim = gap / 3  # each part rests on a pad of its own, a little larger than it
            trays.append(Tray(kind, (x + rx - rim, y + ry - rim, 0.0), (x + w - rx + rim, y + d - ry + rim, top)))
            fill[i] = (x, y + d + gap, max(row, w))
    return Layout(dict(stations), starts, tuple(trays))
