"""Grasping and joining: which grasp of a part works at its tray and at its slot, the straight entries,
and the hand-over of a part from where it lies to the arm (a grasp) and from the arm to its assembly (a join).

The grasp is chosen at the pick among the faces of the part's box and four turns about the tool axis: the
first that IK reaches collision-free at grasp, approach and insertion, preferring a tool that points down.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator

import numpy as np

from .cellstate import Span, UnreachableError
from .coordinate import Coordinated
from .motion import solve, straight
from .robot import Array
from .world import State, World

APPROACH = 0.03  # metres before a grasp, and of a retreat
CLEARANCE = 0.035  # metres out of the slot where an insertion starts, at least
MARGIN = 0.01  # metres beyond where a part is clear of its assembly where an insertion starts, at least
LIFT = 0.03
EMBED_STEP = 0.002  # metres between the poses tried along a slot's axis for where a part is clear
EMBED_MAX = 0.6  # metres: no part of a bundled cell's products travels further inside its assembly
AXIAL_DEPTH = 0.004  # metres a driver's tool centre point sits inside a screw's head end
EMBED_PROBE = 0.005  # metres across its axis a part is moved to tell whether it is out of an opening


def embedded(world: World, state: State, group: dict[str, Array], into: Iterable[str], axis: Array) -> float:
    """Return the least distance, in steps of ``EMBED_STEP``, that the parts ``group`` (slot -> pose in
    their slots) must travel out along ``axis`` to be clear of the parts ``into`` (their assembly, posed
    in ``state``): where neither they nor they moved ``EMBED_PROBE`` across the axis either way touch it.
    So a part in a groove or an opening (clear, but with no play across) is inside until it is out of it;
    ``EMBED_MAX`` when it never is."""
    others = {f"part/{s}" for s in into}
    if not others:
        return 0.0
    moving = world.mask([f"part/{s}" for s in group])
    side = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side)
    across = [np.zeros(3)] + [sign * EMBED_PROBE * v for v in (side, np.cross(axis, side)) for sign in (1.0, -1.0)]
    for k in range(int(EMBED_MAX / EMBED_STEP) + 1):
        clear = True
        for offset in across:
            shift = np.eye(4)
            shift[:3, 3] = axis * (k * EMBED_STEP) + offset
            parts = {**state.parts, **{s: shift @ m for s, m in group.items()}}
            hits = world.collisions(State(state.q, state.tools, parts), moving)
            if any(c.a in others or c.b in others for c in hits):
                clear = False
                break
        if clear:
            return k * EMBED_STEP
    return EMBED_MAX


class Grasping(Coordinated):
    """The coordinated motions with the grasps and joins that move parts between trays, tools and assemblies."""


    def _grasps(self, root: str) -> Iterator[Array]:
        """Yield TCP poses relative to the part ``root``: each face of its box, four turns about the tool; a
        part a driver or wrench turns only along its slot's axis (:meth:`_axial_grasps`)."""
        kind = self.prep.geometry.slot(root).type
        if kind in self.prep.driven:
            yield from self._axial_grasps(root)
            return
        lo, hi = self.prep.geometry.extent(kind)
        centre, half = (lo + hi) / 2, (hi - lo) / 2
        for axis in range(3):
            for sign in (1.0, -1.0):
                n = np.zeros(3)
                n[axis] = sign
                z = -n  # the tool points into the face
                x = np.array([0.0, 0.0, 1.0]) if axis != 2 else np.array([1.0, 0.0, 0.0])
                y = np.cross(z, x)
                depth = min(float(half[axis]) * 0.5, 0.012)
                for turn in range(4):
                    ang = turn * math.pi / 2
                    xr = math.cos(ang) * x + math.sin(ang) * y
                    m = np.eye(4)
                    m[:3, :3] = np.column_stack([xr, np.cross(z, xr), z])
                    m[:3, 3] = centre + n * (float(half[axis]) - depth)
                    yield m

    def _axial_grasps(self, root: str) -> Iterator[Array]:
        """Yield TCP poses relative to a screw ``root`` with the tool's axis on the screw's: pointing along
        ``-axis`` (into the slot), at its head end (the box's centre line, ``AXIAL_DEPTH`` into the part, as a
        bit sits in a screw head), eight turns about it. So the turn of a ``screw`` about the tool's axis
        is a turn about the screw's own axis, and the insertion and the retreat along the tool follow it."""
        lo, hi = self.prep.geometry.extent(self.prep.geometry.slot(root).type)
        centre = (lo + hi) / 2
        n = self.prep.targets[root][:3, :3].T @ self.approach[root]  # the axis in the part's frame
        n /= np.linalg.norm(n)
        reach = max(float((np.array(c) - centre) @ n) for c in itertools.product(*zip(lo, hi, strict=True)))
        z = -n
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        for turn in range(8):
            ang = turn * math.pi / 4
            xr = math.cos(ang) * x + math.sin(ang) * np.cross(z, x)
            m = np.eye(4)
            m[:3, :3] = np.column_stack([xr, np.cross(z, xr), z])
            m[:3, 3] = centre + n * (reach - min(reach * 0.5, AXIAL_DEPTH))
            yield m

    def _length_along_axis(self, root: str) -> float:
        """Return the part ``root``'s length along its slot's axis (its box's extent along it): a screw's."""
        lo, hi = self.prep.geometry.extent(self.prep.geometry.slot(root).type)
        n = self.prep.targets[root][:3, :3].T @ self.approach[root]
        return float(np.abs(n) @ (hi - lo))

    def _choose_grasp(self, arm: str, root: str, t: float) -> tuple[Array, Array, Array]:
        """Return (grasp relative to the part, joints at the pre-grasp, joints at the grasp)."""
        a = self.arms[arm]
        start = self.part_poses(t)[root]
        target = self.prep.targets[root]
        axis = self.approach[root]
        group = self.members[root]
        parent = self.prep.geometry.slot(root).parent
        into = self.members.get(parent, set()) if parent else set()
        ranked = sorted(self._grasps(root), key=lambda g: float((start @ g)[2, 2] + (target @ g)[2, 2]))
        reasons: list[str] = []
        for g in ranked:
            if (start @ g)[2, 2] > 0.35 or (target @ g)[2, 2] > 0.35:
                continue  # the tool would point up from under the part
            grasp = start @ g
            pre = grasp.copy()
            pre[:3, 3] -= grasp[:3, 2] * APPROACH
            q_grasp = self._ik(arm, grasp, a.q, t, group)
            if q_grasp is None:
                reasons.append(self._unreached(arm, grasp, a.q, t, group, "the grasp"))
                continue
            q_pre = self._ik(arm, pre, q_grasp, t, group)
            if q_pre is None:
                reasons.append(self._unreached(arm, pre, q_grasp, t, group, "the approach to the grasp"))
                continue
            lift = grasp.copy()
            lift[2, 3] += LIFT
            if self._entry(arm, pre, grasp, t, group) is None or self._entry(arm, grasp, lift, t, group) is None:
                reasons.append("the straight approach or lift collides")
                continue
            place = target @ g
            out = place.copy()
            out[:3, 3] += axis * self._out_of_slot(root, t)
            held_before = a.held
            a.held = root
            self.grasp[arm] = g
            ok = True
            for pose, name, touch in ((out, "the approach to the slot", set()), (place, "the slot", into)):
                if ok and self._ik(arm, pose, q_grasp, t, touch) is None:
                    reasons.append(self._unreached(arm, pose, q_grasp, t, touch, name))
                    ok = False
            a.held = held_before
            if ok:
                return g, q_pre, q_grasp
        raise UnreachableError(f"arm {arm} cannot reach part {root} (instance "
                               f"{self.prep.assignment.instance(root)}) at its tray and its slot: no grasp works "
                               f"(the best: {reasons[0] if reasons else 'the tool would point up from under it'})")

    def _out_of_slot(self, root: str, t: float) -> float:
        """Return how far out of its slot, along the slot's axis, the part ``root`` (with the group it roots)
        starts its insertion: ``CLEARANCE``, or ``MARGIN`` beyond the least distance at which it is clear of
        the assembly it joins (as that assembly stands at ``t``) where that is further. A drawer's insertion
        thus starts before it is in the box's opening (not 3.5 cm out of its slot, inside the opening with
        0.6 mm of play a side): the free motion ends where the part is clear, and the straight insertion
        does the threading."""
        parent = self.prep.geometry.slot(root).parent
        into = frozenset(self.members.get(parent, set()) if parent else ())
        key = (root, into)
        if key not in self._embed:
            self._embed[key] = self._embedded(root, into, t)
        return max(CLEARANCE, self._embed[key] + MARGIN)

    def _embedded(self, root: str, into: frozenset[str], t: float) -> float:
        poses = self.part_poses(t)
        rel = {s: np.linalg.inv(poses[root]) @ poses[s] for s in self.members[root]}
        at = {s: self.prep.targets[root] @ r for s, r in rel.items()}
        return embedded(self.world, self.state(t), at, into, self.approach[root])

    def _entry(self, arm: str, pre: Array, final: Array, t: float, touching: set[str], spin: float = 0.0,
               near: Array | None = None, thread: float = 0.0) -> tuple[Array, tuple[Array, ...]] | None:
        """Return joints at ``pre`` and the straight path from there to ``final`` (turning by ``spin`` over
        its last ``thread`` metres, or all of it), trying each IK branch at ``pre`` (nearest ``near``
        first) until the whole path is collision-free but for the other arms; None when no branch is."""
        return next(self._entries(arm, pre, final, t, touching, spin, near, thread), None)

    def _entries(self, arm: str, pre: Array, final: Array, t: float, touching: set[str], spin: float = 0.0,
                 near: Array | None = None, thread: float = 0.0) -> Iterator[tuple[Array, tuple[Array, ...]]]:
        """Yield what :meth:`_entry` returns for every IK branch at ``pre`` whose path is free, nearest first."""
        place = self.prep.scene.arm(arm)
        length = self.prep.scene.tools[self.arms[arm].tool]
        check = self._checker(arm, t, touching)
        engage = final.copy()
        engage[:3, 3] -= final[:3, 2] * thread  # back along the tool, which points into the slot
        for q in solve(self.robot, place.base, length, pre, self.arms[arm].q if near is None else near):
            if thread > 0:
                path = straight(self.robot, place.base, length, q, engage)
                rest = None if path is None else straight(self.robot, place.base, length, path[-1], final, spin=spin)
                path = None if path is None or rest is None else path + rest[1:]
            else:
                path = straight(self.robot, place.base, length, q, final, spin=spin)
            if path is None:
                continue
            if all(not self._others_out(arm, check(x)) for x in path[::3] + path[-1:]):
                yield q, path

    def _unreached(self, arm: str, pose: Array, near: Array, t: float, touching: set[str], name: str) -> str:
        place = self.prep.scene.arm(arm)
        sols = solve(self.robot, place.base, self.prep.scene.tools[self.arms[arm].tool], pose, near)
        if not sols:
            return f"{name} at {np.round(pose[:3, 3], 3).tolist()} is out of reach"
        return f"{name} collides: {self._why(arm, t, sols[0], touching)}"

    def _carry(self, arm: str, root: str, t: float, grasp: Array) -> None:
        a = self.arms[arm]
        a.held = root
        self.grasp[arm] = grasp
        rel_root = np.linalg.inv(grasp)
        poses = self.part_poses(t)
        tcp = poses[root] @ grasp
        for sid in self.members[root]:
            self.spans[sid][-1].t1 = t
            self.spans[sid].append(Span(t, math.inf, None, arm, np.linalg.inv(tcp) @ poses[sid]))
        self.events.append({"t": round(t, 4), "event": "grasp", "slot": root, "arm": arm,
                            "rel": rel_root.round(6).tolist()})

    def _join(self, arm: str, root: str, t: float) -> None:
        poses = self.part_poses(t)
        a = self.arms[arm]
        parent = self.prep.geometry.slot(root).parent
        for sid in self.members[root]:
            self.spans[sid][-1].t1 = t
            self.spans[sid].append(Span(t, math.inf, poses[sid]))
        if parent is not None:
            self.members[parent] |= self.members[root]
        self.placed |= self.members[root]
        a.held = None
        self.events.append({"t": round(t, 4), "event": "join", "slot": root, "to": parent, "arm": arm})
