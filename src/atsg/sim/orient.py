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
keeps the first that leaves no slot that no arm reaches (else the one that leaves fewest, then fewest
(slot, arm) pairs that an arm does not reach).
Reaching is kinematics only (an IK solution within the joint limits, no collisions): for a part a driver
or wrench turns, the tool along the slot's axis at the slot and 4 cm out along it, at any of eight turns
about it; for any other part, the tool pointing down at the part's centre in its slot and 4 cm out along
the slot's axis. The trays do not turn: a part waits as it would at no turn, and the arm turns it on the
way (the grasp is kept from the tray to the slot).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Literal, overload

import numpy as np

from .assign import matching
from .geometry import Geometry
from .motion import solve
from .robot import Array, frames
from .scene import Scene, approach_axes, lowest, target_poses, yaw_pose

# degrees about the vertical, tried in this order: the quarter turns, the eighths, then every 15 degrees
YAWS = (0.0, 180.0, 90.0, 270.0, 45.0, 135.0, 225.0, 315.0, *(float(d) for d in range(15, 360, 15) if d % 45))
OUT = 0.04  # metres out of the slot along its axis where the reach is tested too
DRIVEN_OUT = 0.01  # metres further out for a driven fastener: its head, and its insertion starting further out
TURNS = 8  # turns about the tool's axis tried for a driven part
TRAY_MARGIN = 0.005  # metres an assembly's footprint keeps off a tray region
KEEP_MARGIN = 0.02  # metres a wrist keeps, beyond its links' radius, off another assembly (its joints stand
# for its links, whose capsules reach beyond them: a 0.4 mm graze of the colour box by a wrist at the drawer)
ASSEMBLY_GAP = 0.06  # metres a turned assembly keeps from another (or as far as it was unturned, if nearer)


@overload
def footprint(geometry: Geometry, stations: Mapping[str, Array], root: str) -> Array: ...
@overload
def footprint(geometry: Geometry, stations: Mapping[str, Array], root: str,
              heights: Literal[True]) -> tuple[Array, float]: ...


def footprint(geometry: Geometry, stations: Mapping[str, Array], root: str,
              heights: bool = False) -> Array | tuple[Array, float]:
    """Return the corners (n x 2, world x and y) of the boxes of the assembly rooted at ``root`` (its root
    and every slot joined onto it) as it stands finished at its station (``heights``: and its top's height)."""
    targets = target_poses(geometry, stations)
    pts = []
    for s in geometry.slots:
        if s.id == root or s.parent == root:
            lo, hi = geometry.extent(s.type)
            pts += [(targets[s.id] @ np.array([x, y, z, 1.0]))[:3] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                    for z in (lo[2], hi[2])]
    arr = np.array(pts)
    return (arr[:, :2], float(arr[:, 2].max())) if heights else arr[:, :2]


@dataclass(frozen=True, slots=True)
class Turn:
    """How an assembly stands at its station: turned ``yaw`` degrees about the vertical through the centre
    of its footprint, then moved by ``shift`` (metres: onto the station, or onto another one, free, and
    up or down to its pedestal)."""

    yaw: float = 0.0
    shift: tuple[float, float, float] = (0.0, 0.0, 0.0)


def turned(geometry: Geometry, stations: Mapping[str, Array], turns: Mapping[str, Turn]) -> dict[str, Array]:
    """Return the station poses of the assemblies turned and moved as ``turns`` says (per root)."""
    out = dict(stations)
    for root, turn in turns.items():
        if turn == Turn():
            continue
        pts = footprint(geometry, stations, root)
        pivot = (pts.min(axis=0) + pts.max(axis=0)) / 2
        spin = yaw_pose((pivot[0] + turn.shift[0], pivot[1] + turn.shift[1], turn.shift[2]), turn.yaw)
        out[root] = spin @ yaw_pose((-pivot[0], -pivot[1], 0.0), 0.0) @ stations[root]
    return out


def clear_of_trays(scene: Scene, pts: Array) -> bool:
    """Whether no corner of a footprint lies on a tray region (or within ``TRAY_MARGIN`` of one)."""
    g = TRAY_MARGIN
    return not any(((pts[:, 0] > lo[0] - g) & (pts[:, 0] < hi[0] + g) & (pts[:, 1] > lo[1] - g)
                    & (pts[:, 1] < hi[1] + g)).any() for lo, hi in scene.tray_regions)


def _gap(a: Array, b: Array) -> float:
    """Return how far apart the xy boxes round two footprints are (negative where they overlap)."""
    return float(max(a[:, 0].min() - b[:, 0].max(), b[:, 0].min() - a[:, 0].max(),
                     a[:, 1].min() - b[:, 1].max(), b[:, 1].min() - a[:, 1].max()))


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


Keep = tuple[tuple[float, float], tuple[float, float], float]  # an xy box, and how high what stands on it is


def _clear(scene: Scene, base: Array, q: Array, keep: Sequence[Keep], margin: float = 0.0) -> bool:
    """Whether the wrist of joints ``q`` (its joints and flange, its links' radius and ``margin`` round them)
    keeps above what stands on each box of ``keep`` wherever it is over one."""
    r = max(scene.robot.link_radius) + margin
    for f in frames(scene.robot, q)[4:]:
        x, y, z = (base @ f)[:3, 3]
        if any(z < top + r and lo[0] - r < x < hi[0] + r and lo[1] - r < y < hi[1] + r for lo, hi, top in keep):
            return False
    return True


def reaches(scene: Scene, arm: int, tool: float, centre: Array, axis: Array, along: bool,
            keep: Sequence[Keep] = (), near: Sequence[Keep] = ()) -> bool:
    """Whether arm ``arm`` of ``scene`` (with a tool ``tool`` metres long) has an IK solution at a tool pose
    at ``centre`` and at the same pose ``OUT`` metres out along ``axis``, its wrist clear of ``keep`` (the
    trays) and, by ``KEEP_MARGIN`` more, of ``near`` (the other assemblies) (:func:`_clear`: a driver along
    a low horizontal bolt reaches back over the trays beside the station or the assembly at the other)."""
    place = scene.arms[arm]
    home = np.array(place.home)
    if along and axis[2] < -0.35:
        return False  # a driver pointing up from under the part
    for m in _tool_poses(centre, np.array([0.0, 0.0, -1.0]), axis, along):
        out = m.copy()
        out[:3, 3] += axis * OUT
        if all(any(_clear(scene, place.base, q, keep) and _clear(scene, place.base, q, near, KEEP_MARGIN)
                   for q in solve(scene.robot, place.base, tool, pose, home, first=not (keep or near)))
               for pose in (m, out)):
            return True
    return False


def reacher(geometry: Geometry, scene: Scene, stations: Mapping[str, Array],
            driven: frozenset[str], over: Mapping[str, float] | None = None) -> Callable[[int, str], bool]:
    """Return whether arm ``k`` of ``scene`` reaches slot ``sid`` (:func:`reaches`: along its axis for a
    ``driven`` type, its wrist above the trays where ``over[sid]`` says the parts still waiting when it is
    joined reach; else pointing down at its centre) with the assemblies standing at ``stations``."""
    targets = target_poses(geometry, stations)
    axes = approach_axes(geometry, stations)
    tool = max(scene.tools.values())
    others: dict[str, Keep] = {}
    for root in stations:
        pts, top = footprint(geometry, stations, root, heights=True)
        others[root] = ((float(pts[:, 0].min()), float(pts[:, 1].min())),
                        (float(pts[:, 0].max()), float(pts[:, 1].max())), top)

    def reach(k: int, sid: str) -> bool:
        slot = geometry.slot(sid)
        lo, hi = geometry.extent(slot.type)
        centre = targets[sid][:3, :3] @ ((lo + hi) / 2) + targets[sid][:3, 3]
        keep: list[Keep] = []
        near: list[Keep] = []
        if slot.type in driven:  # the wrist behind a driver along a horizontal screw reaches back a long way
            # the driver's tool centre point sits in the screw's head, as the grasp puts it
            half = float(np.abs(targets[sid][:3, :3].T @ axes[sid]) @ (hi - lo)) / 2
            centre = centre + axes[sid] * (half + DRIVEN_OUT)
            high = (over or {}).get(sid, 0.0)
            keep += [(a, b, high) for a, b in scene.tray_regions] if high > 0 else []
            near += [box for root, box in others.items() if root not in (sid, slot.parent)]
        return reaches(scene, k, tool, centre, axes[sid], slot.type in driven, keep, near)

    return reach


Demand = tuple[Sequence[int], Sequence[str]]  # the arms (indices) picking a group of instances, their slots


def _known(got: Mapping[tuple[int, str], bool], k: int, sid: str) -> bool:
    return got[(k, sid)]


def score(geometry: Geometry, scene: Scene, stations: Mapping[str, Array], root: str, driven: frozenset[str],
          over: Mapping[str, float] | None = None, demand: Sequence[Demand] = (), worst: int = 1 << 30
          ) -> tuple[int, int]:
    """Return (the slots of the assembly rooted at ``root`` that no arm reaches, or with ``demand`` (the plan's
    dealing: :func:`assign.interchangeable` by arm) the instances that get no slot their arm reaches;
    the (slot, arm) pairs not reached) with the assemblies standing at ``stations``. Once the first exceeds
    ``worst`` the count stops there (no better than a placement already tried)."""
    reach = reacher(geometry, scene, stations, driven, over)
    mine = {s.id for s in geometry.slots if s.parent == root}
    arms = range(len(scene.arms))
    groups = [g for g in demand if g[1] and g[1][0] in mine] or [((), (sid,)) for sid in sorted(mine)]
    unmet = pairs = 0
    for wants, slots in groups:
        got = {(k, sid): reach(k, sid) for sid in slots for k in arms}
        pairs += sum(not v for v in got.values())
        if wants:
            unmet += len(wants) - len(matching(wants, slots, partial(_known, got)))
        else:
            unmet += sum(not any(got[(k, sid)] for k in arms) for sid in slots)
        if unmet > worst:
            break
    return unmet, pairs


def choose_turns(geometry: Geometry, scene: Scene, stations: Mapping[str, Array], driven: frozenset[str],
                 over: Mapping[str, float] | None = None, demand: Sequence[Demand] = ()) -> dict[str, Turn]:
    """Return how each assembly stands at its station: as it is when some arm reaches every slot of it (a
    product that runs is not moved), else the first of the turns of :data:`YAWS`, about its footprint's
    centre where it is, with that centre moved onto its station, or onto a station no assembly takes (on
    that one's pedestal), with the least :func:`score` that keeps it off the trays (``over``: per slot,
    how high the parts still waiting on the trays when it is joined reach)."""
    turns: dict[str, Turn] = {}
    for root in stations:
        best = (score(geometry, scene, stations, root, driven, over, demand), Turn())
        pts = footprint(geometry, stations, root)
        centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
        at_z = lowest(geometry, root, stations[root])
        free = scene.stations[len(stations):]
        shifts = [(0.0, 0.0, 0.0), (float(stations[root][0, 3] - centre[0]), float(stations[root][1, 3] - centre[1]),
                                    0.0)]
        shifts += [(x - float(centre[0]), y - float(centre[1]), h - at_z) for x, y, h in free]
        shifts = [x for k, x in enumerate(shifts) if k == 0 or np.abs(np.array(x)).max() > 1e-3]
        candidates = [Turn(yaw, shift) for yaw in YAWS for shift in shifts]  # the least turn first
        others = [footprint(geometry, turned(geometry, stations, turns), r) for r in stations if r != root]
        room = min([ASSEMBLY_GAP, *(_gap(pts, o) for o in others)])
        for turn in candidates[1:] if best[0][0] > 0 else ():
            at = turned(geometry, stations, {root: turn})
            mine = footprint(geometry, at, root)
            if not clear_of_trays(scene, mine) or any(_gap(mine, o) < room - 1e-9 for o in others):
                continue  # turned onto the trays, where its parts wait, or nearer another assembly
            got = score(geometry, scene, at, root, driven, over, demand, best[0][0])
            if got < best[0]:
                best = (got, turn)
            if got[0] == 0:
                break  # every slot reached by an arm (that picks it): the first such turn, the least
        turns[root] = best[1]
    return turns
