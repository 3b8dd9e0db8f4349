"""A plan's timelines -> timed joint trajectories for every arm, each motion planned and checked.

The tasks of all arms (a task's pick, move, motion and release together; a tool change alone) are taken in
the order of their scheduled start. Each primitive becomes motions:

- ``change_tool``: a free motion to the arm's tool rack, then the new tool is mounted;
- ``pick``: a free motion to 4 cm before the grasp, a straight approach, the grasp (the part, or the whole
  sub-assembly it roots, is carried from then on), a straight lift;
- ``move``: a free motion to the approach pose, the part held out along its slot's axis where it is clear
  of its assembly: 1 cm beyond where it is out of it, at least 3.5 cm (:meth:`~.grasp.Grasping._out_of_slot`);
- ``motion``: straight along the slot's axis into the slot; ``screw`` comes along the screw's axis (a
  driver or wrench holds a screw along it, :meth:`~.grasp.Grasping._axial_grasps`) until the screw's tip
  meets its hole, then turns the tool a full turn about that axis while it advances the screw's length
  (the thread's pitch in a pseudo model: one turn, as far as a UR3e's last joint turns without letting
  go); then the part is joined (welded) to its assembly;
- ``release``: the tool lets go and retreats along its axis (3, 6 or 9 cm), or else the way the part came in.

The grasp is chosen at the pick among the faces of the part's box and four turns about the tool axis
(:mod:`.grasp`). Free motions are planned and coordinated with the other arm by :mod:`.coordinate`.

A primitive starts at its scheduled start, or later: when its arm is done with the one before, and when
every primitive of the other arms that the plan ends before it starts has ended. So a primitive that
takes longer than its slot delays only what follows it in the schedule's order, and the slack of those
done faster takes the delay up (``reclaim=False``: every overrun shifts everything after it, as before).
The delays are reported.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator

import numpy as np

from ..errors import AtsgError
from ..model import Atsg
from ..plan.cell import seconds
from ..plan.timeline import Kind, Plan, Primitive
from .cellmodel import Prepared
from .cellstate import DT, Trajectories, UnreachableError
from .coordinate import RESOLUTION
from .grasp import APPROACH, LIFT, Grasping
from .motion import direct, straight
from .robot import Array

__all__ = ["Runner", "Trajectories", "UnreachableError", "run"]


class Runner(Grasping):
    """One kinematic run of ``plan`` in ``prep``'s cell (mutable; :func:`run` is the entry point)."""

    def primitive(self, arm: str, p: Primitive) -> None:
        a = self.arms[arm]
        start = max(a.t, self._ready(arm, p))
        self._hold(arm, start)
        t = start
        what = f"{p.kind.value} of {p.unit}"
        if p.kind is Kind.CHANGE_TOOL:
            rack = np.eye(4)
            rack[:3, :3] = np.diag([1.0, -1.0, -1.0])  # pointing down
            rack[:3, 3] = self.prep.scene.arm(arm).changer
            goals = self._iks(arm, rack, a.q, t, set())
            if (first := next(goals, None)) is None:
                raise UnreachableError(f"arm {arm} cannot reach its tool rack at {list(rack[:3, 3])}")
            t = self._free_to(arm, t, itertools.chain((first,), goals), what, set())[0]
            a.tool = p.tool
            self.tools[arm].append((t, p.tool))
        elif p.kind is Kind.PICK:
            root = self.slot_of[p.part_instance] if p.part_instance is not None else ""
            grasp, _, _ = self._choose_grasp(arm, root, t)
            group = self.members[root]
            at = self.part_poses(t)[root] @ grasp
            pre = at.copy()
            pre[:3, 3] -= at[:3, 2] * APPROACH
            entries = self._entries(arm, pre, at, t, group)  # each IK branch at the approach, nearest first
            if (entry := self._free_entry(arm, t, entries, what, group)) is None:
                raise UnreachableError(f"arm {arm} cannot approach part {root} in a straight line")
            t = self._go(arm, entry[0], list(entry[1]), True, group, what)
            self._carry(arm, root, t, grasp)
            lift = self._tcp(arm, a.q)
            lift[2, 3] += LIFT
            path = straight(self.robot, self.prep.scene.arm(arm).base, self.prep.scene.tools[a.tool], a.q, lift)
            if path is None:
                raise UnreachableError(f"arm {arm} cannot lift part {root}")
            t = self._go(arm, t, list(path), True, group, what)
        elif p.kind is Kind.MOVE:
            root = a.held or ""
            parent = self.prep.geometry.slot(root).parent
            into = self.members.get(parent, set()) if parent else set()
            place = self.prep.targets[root] @ self.grasp[arm]
            out = place.copy()
            self.inserted[root] = self._out_of_slot(root, t)
            out[:3, 3] += self.approach[root] * self.inserted[root]
            screw = bool(p.unit) and self.motion_of.get(p.unit) == "screw"
            thread = min(self.inserted[root], self._length_along_axis(root)) if screw else 0.0
            found = self._nearest_entries(arm, out, place, t, into,
                                          (2 * math.pi, -2 * math.pi) if screw else (0.0,), thread)
            entry = self._free_entry(arm, t, found, what, set())  # only the insertion may touch the assembly
            if entry is None:
                raise UnreachableError(f"arm {arm} cannot reach the slot of part {root} "
                                       f"(instance {self.prep.assignment.instance(root)}) along its axis")
            t, self.insertion[arm] = entry
        elif p.kind is Kind.MOTION:
            root = a.held or ""
            parent = self.prep.geometry.slot(root).parent
            into = self.members.get(parent, set()) if parent else set()
            t = self._go(arm, t, list(self.insertion.pop(arm)), True, into, what)
            self._join(arm, root, t)
        elif p.kind is Kind.RELEASE:
            done = self.slot_of.get(p.part_instance) if p.part_instance is not None else None
            touching = set(self.placed) if done is None else self.members[done] | set(self.placed)
            path = None
            for k in (1, 2, 3):  # back out along the tool until it is clear of everything
                back = self._tcp(arm, a.q)
                back[:3, 3] -= back[:3, 2] * APPROACH * k
                path = straight(self.robot, self.prep.scene.arm(arm).base, self.prep.scene.tools[a.tool], a.q, back)
                if path is not None and self._clear(arm, t, path[-1], set(), alone=True):
                    break
                path = None
            if path is None and done in self.inserted:  # else back out the way the part came in
                back = self._tcp(arm, a.q)
                back[:3, 3] += self.approach[done] * self.inserted[done]
                path = straight(self.robot, self.prep.scene.arm(arm).base, self.prep.scene.tools[a.tool], a.q, back)
                if path is not None and not self._clear(arm, t, path[-1], set(), alone=True):
                    path = None
            if path is None:
                raise UnreachableError(f"arm {arm} cannot retreat clear of {p.part} ({done})")
            t = self._go(arm, t, list(path), True, touching, what)
        else:
            raise AtsgError(f"{what}: atsg sim does not simulate {p.kind.value!r} primitives (holding: arm)")
        if self.reclaim:
            a.t = t
        else:
            if t > seconds(p.end) + self.delay + 1e-9:
                self.delay += t - (seconds(p.end) + self.delay)
            a.t = max(t, seconds(p.end) + self.delay)
        self._hold(arm, a.t)
        self.finished.append((seconds(p.end), a.t, arm))
        self.executed[arm].append({"kind": p.kind.value, "unit": p.unit, "part_instance": p.part_instance,
                                   "scheduled": [seconds(p.start), seconds(p.end)], "start": round(start, 4),
                                   "end": round(a.t, 4), "busy_until": round(t, 4)})

    def _nearest_entries(self, arm: str, out: Array, place: Array, t: float, into: set[str],
                         spins: tuple[float, ...], thread: float) -> Iterator[tuple[Array, tuple[Array, ...]]]:
        """Yield the insertion's start joints and path (:meth:`_entries`) for each IK branch and each turn
        of ``spins`` in turn: first the first branch whose straight joint segment from where the arm stands
        is free (its free motion needs no search; a nearer branch may lie across the table, through a
        search that fails), then the others, nearest first."""
        check = self._checker(arm, t, set())

        def valid(q: Array) -> bool:
            return not self._others_out(arm, check(q))

        for spin in spins:
            nearer = []
            rest = self._entries(arm, out, place, t, into, spin, thread=thread)
            for entry in rest:
                if direct(valid, self.arms[arm].q, entry[0], RESOLUTION):
                    yield entry
                    break
                nearer.append(entry)
            yield from nearer
            yield from rest

    def _free_entry(self, arm: str, t: float, entries: Iterator[tuple[Array, tuple[Array, ...]]], what: str,
                    touching: set[str]) -> tuple[float, tuple[Array, ...]] | None:
        """Make the free motion to the start of the first of ``entries`` (joints, straight path on from
        there) that a search reaches (:meth:`_free_to`); return its end and that entry's path, or None when
        there is no entry at all."""
        taken: list[tuple[Array, ...]] = []

        def goals() -> Iterator[Array]:
            for q, path in entries:
                taken.append(path)
                yield q

        starts = goals()
        if (first := next(starts, None)) is None:
            return None
        end, k = self._free_to(arm, t, itertools.chain((first,), starts), what, touching)
        return end, taken[k]

    def _ready(self, arm: str, p: Primitive) -> float:
        """Return the earliest start of ``p``: its scheduled start, or later once every primitive of the other
        arms that the plan ends before ``p`` starts has ended (a delay reaches only what comes after it in
        the schedule's order, and the slack of primitives done faster than planned takes it up); without
        ``reclaim``, its scheduled start shifted by every overrun so far (a global shift)."""
        s = seconds(p.start)
        if not self.reclaim:
            return s + self.delay
        return max([s, *(end for planned, end, who in self.finished if who != arm and planned <= s + 1e-9)])

    def run(self) -> Trajectories:
        # A task's pick, move, motion and release are planned together: an arm is never left holding a
        # part at the end of what is planned of it, so an arm in the way has always finished a task and
        # can be sent home (a part held cannot be put down anywhere).
        items: list[tuple[int, int, str, list[Primitive]]] = []
        for lane in self.plan.lanes:
            for i, p in enumerate(lane.primitives):
                if p.kind in (Kind.MOVE, Kind.MOTION, Kind.RELEASE) and items and items[-1][2] == lane.arm:
                    items[-1][3].append(p)
                else:
                    items.append((p.start, i, lane.arm, [p]))
        for _, _, arm, prims in sorted(items, key=lambda x: (x[0], x[1])):
            for p in prims:
                self.primitive(arm, p)
        return self.partial()

    def partial(self) -> Trajectories:
        """Return what is planned so far (all of it once :meth:`run` returned; after an error, up to it)."""
        end = max(a.t for a in self.arms.values())
        for arm in self.arms:
            self._hold(arm, end)
        spans = {s: tuple((x.t0, x.t1, x.pose, x.arm, x.rel) for x in v) for s, v in self.spans.items()}
        arms = {n: (tuple(a.times), tuple(a.qs)) for n, a in self.arms.items()}
        return Trajectories(DT, arms, {a: tuple(v) for a, v in self.tools.items()}, spans, tuple(self.events),
                            {a: tuple(v) for a, v in self.executed.items()}, tuple(self.motions), end)


def run(graph: Atsg, plan: Plan, prep: Prepared, planner: str = "rrtconnect") -> Trajectories:
    """Plan every motion of ``plan`` in ``prep``'s cell; raise :class:`UnreachableError` when an arm cannot."""
    return Runner(graph, plan, prep, planner).run()
