"""Each assembly's turn about the vertical at its station, chosen so that the arms reach every slot of it.

An assembly stands at its station in its build orientation; turned about the vertical it is built the
same way, but its slots face the arms differently. A screw is driven along its own axis, so a screw whose
axis points at an arm's base from beside the other arm cannot be driven by either (one would reach across
its own base, inside its inner limit; the other beyond its reach): the colour box's drawer, whose side
screws lie along the line between the dual-arm cell's bases. A part whose slot is inside an arm's inner
limit (the bookshelf's end dowels, 0.09 m from the left arm's base axis) cannot be reached by that arm.

:func:`choose_turns` leaves an assembly as it is where some arm reaches each of its slots (a product that
runs stays as it was); else it tries the turns of :data:`YAWS` (about the centre of its footprint, where
it is, then with that centre moved onto the station: the bookshelf's root has its frame at one end) and
keeps the first that leaves fewest slots that no arm reaches, then fewest (slot, arm) pairs that an arm
does not (the plan deals parts to arms without geometry: the bookshelf's end dowels go to the left arm).
Reaching is kinematics only (an IK solution within the joint limits, no collisions): for a part a driver
or wrench turns, the tool along the slot's axis at the slot and 4 cm out along it, at any of eight turns
about it; for any other part, the tool pointing down at the part's centre in its slot and 4 cm out along
the slot's axis. The trays do not turn: a part waits as it would at no turn, and the arm turns it on the
way (the grasp is kept from the tray to the slot).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np

from .geometry import Geometry
from .motion import solve
from .robot import Array
from .scene import Scene, approach_axes, target_poses, yaw_pose

YAWS = tuple(float(d) for d in range(0, 360, 15))  # degrees about the vertical, tried in this order
OUT = 0.04  # metres out of the slot along its axis where the reach is tested too
TURNS = 8  # turns about the tool's axis tried for a driven part
TRAY_MARGIN = 0.005  # metres an assembly's footprint keeps off a tray region


def footprint(geometry: Geometry, stations: Mapping[str, Array], root: str) -> Array:
    """Return the corners (n x 2, world x and y) of the boxes of the assembly rooted at ``root`` (its root
    and every slot joined onto it) as it stands finished at its station."""
    targets = target_poses(geometry, stations)
    pts = []
    for s in geometry.slots:
        if s.id == root or s.parent == root:
            lo, hi = geometry.extent(s.type)
            pts += [(targets[s.id] @ np.array([x, y, z, 1.0]))[:2] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                    for z in (lo[2], hi[2])]
    return np.array(pts)


@dataclass(frozen=True, slots=True)
class Turn:
    """How an assembly stands at its station: turned ``yaw`` degrees about the vertical through the centre
    of its footprint, then moved by ``shift`` (metres, x and y)."""

    yaw: float = 0.0
    shift: tuple[float, float] = (0.0, 0.0)


def turned(geometry: Geometry, stations: Mapping[str, Array], turns: Mapping[str, Turn]) -> dict[str, Array]:
    """Return the station poses of the assemblies turned and moved as ``turns`` says (per root)."""
    out = dict(stations)
    for root, turn in turns.items():
        if turn == Turn():
            continue
        pts = footprint(geometry, stations, root)
        pivot = (pts.min(axis=0) + pts.max(axis=0)) / 2
        spin = yaw_pose((pivot[0] + turn.shift[0], pivot[1] + turn.shift[1], 0.0), turn.yaw)
        out[root] = spin @ yaw_pose((-pivot[0], -pivot[1], 0.0), 0.0) @ stations[root]
    return out


def clear_of_trays(scene: Scene, pts: Array) -> bool:
    """Whether no corner of a footprint lies on a tray region (or within ``TRAY_MARGIN`` of one)."""
    g = TRAY_MARGIN
    return not any(((pts[:, 0] > lo[0] - g) & (pts[:, 0] < hi[0] + g) & (pts[:, 1] > lo[1] - g)
                    & (pts[:, 1] < hi[1] + g)).any() for lo, hi in scene.tray_regions)


def _tool_poses(centre: Array, down: Array, axis: Array, along: bool) -> Iterator[Array]:
    """Yield tool centre point poses at ``centre``: along ``-axis`` at eight turns (``along``), or pointing
    down (four turns)."""
    z = -axis if along else down
    x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    turns = TURNS if along else 4
    for k in range(turns):
        ang = 2 * math.pi * k / turns
        xr = math.cos(ang) * x + math.sin(ang) * np.cross(z, x)
        m = np.eye(4)
        m[:3, :3] = np.column_stack([xr, np.cross(z, xr), z])
        m[:3, 3] = centre
        yield m


def reaches(scene: Scene, arm: int, tool: float, centre: Array, axis: Array, along: bool) -> bool:
    """Whether arm ``arm`` of ``scene`` (with a tool ``tool`` metres long) has an IK solution at a tool pose
    at ``centre`` and at the same pose ``OUT`` metres out along ``axis``."""
    place = scene.arms[arm]
    home = np.array(place.home)
    if along and axis[2] < -0.35:
        return False  # a driver pointing up from under the part
    for m in _tool_poses(centre, np.array([0.0, 0.0, -1.0]), axis, along):
        out = m.copy()
        out[:3, 3] += axis * OUT
        if solve(scene.robot, place.base, tool, m, home, first=True) and \
                solve(scene.robot, place.base, tool, out, home, first=True):
            return True
    return False


def reacher(geometry: Geometry, scene: Scene, stations: Mapping[str, Array],
            driven: frozenset[str]) -> Callable[[int, str], bool]:
    """Return whether arm ``k`` of ``scene`` reaches slot ``sid`` (:func:`reaches`: along its axis for a
    ``driven`` type, else pointing down at its centre) with the assemblies standing at ``stations``."""
    targets = target_poses(geometry, stations)
    axes = approach_axes(geometry, stations)
    tool = max(scene.tools.values())

    def reach(k: int, sid: str) -> bool:
        kind = geometry.slot(sid).type
        lo, hi = geometry.extent(kind)
        centre = targets[sid][:3, :3] @ ((lo + hi) / 2) + targets[sid][:3, 3]
        return reaches(scene, k, tool, centre, axes[sid], kind in driven)

    return reach


def score(geometry: Geometry, scene: Scene, stations: Mapping[str, Array], root: str,
          driven: frozenset[str]) -> tuple[int, int]:
    """Return (slots of the assembly rooted at ``root`` that no arm reaches, (slot, arm) pairs not reached)
    with the assemblies standing at ``stations``."""
    reach = reacher(geometry, scene, stations, driven)
    none = pairs = 0
    for s in geometry.slots:
        if s.parent != root:
            continue
        got = [reach(k, s.id) for k in range(len(scene.arms))]
        none += not any(got)
        pairs += got.count(False)
    return none, pairs


def choose_turns(geometry: Geometry, scene: Scene, stations: Mapping[str, Array],
                 driven: frozenset[str]) -> dict[str, Turn]:
    """Return how each assembly stands at its station: as it is when some arm reaches every slot of it (a
    product that runs is not moved), else the first of the turns of :data:`YAWS`, about its footprint's
    centre where it is or with that centre moved onto the station, with the least :func:`score` that
    keeps it off the trays."""
    turns: dict[str, Turn] = {}
    for root in stations:
        best = (score(geometry, scene, stations, root, driven), Turn())
        pts = footprint(geometry, stations, root)
        centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
        onto = (float(stations[root][0, 3] - centre[0]), float(stations[root][1, 3] - centre[1]))
        candidates = [Turn(yaw, shift) for shift in ((0.0, 0.0), onto) for yaw in YAWS]
        for turn in candidates[1:] if best[0][0] > 0 else ():
            at = turned(geometry, stations, {root: turn})
            if not clear_of_trays(scene, footprint(geometry, at, root)):
                continue  # turned onto the trays, where its parts wait
            got = score(geometry, scene, at, root, driven)
            if got < best[0]:
                best = (got, turn)
            if got == (0, 0):
                break
        turns[root] = best[1]
    return turns
