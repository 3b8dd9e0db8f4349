"""A plan's timelines -> timed joint trajectories for every arm, each motion planned and checked.

The primitives of all arms are taken in the order of their scheduled start. Each becomes motions:

- ``change_tool``: a free motion to the arm's tool rack, then the new tool is mounted;
- ``pick``: a free motion to 4 cm before the grasp, a straight approach, the grasp (the part, or the whole
  sub-assembly it roots, is carried from then on), a straight lift;
- ``move``: a free motion to the approach pose, the part held 3.5 cm out along its slot's axis;
- ``motion``: straight along the slot's axis into the slot; ``screw`` turns the tool a full turn about the
  screw's axis while it advances; then the part is joined (welded) to its assembly;
- ``release``: the tool lets go and retreats 4 cm along its axis.

The grasp is chosen at the pick among the faces of the part's box and four turns about the tool axis: the
first that IK reaches collision-free at grasp, approach and insertion, preferring a tool that points
down. Free motions are planned by a planner of :data:`~atsg.sim.motion.PLANNERS` against the other arm
where it stands; every timed motion is then checked against the other arm's trajectory over the same
time, and a conflict is resolved by waiting (0.2 s at a time) and, after that, by planning again against
all the poses the other arm takes meanwhile. A primitive that takes longer than its slot in the plan
delays everything after it (a global shift: every order of the schedule is kept); the delays are reported.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import AtsgError
from ..model import Atsg
from ..plan.cell import seconds
from ..plan.timeline import Kind, Plan, Primitive
from .cellmodel import Prepared
from .motion import PLANNERS, search_box, solve, straight, timed, tool_pose
from .robot import Array
from .world import State, World

DT = 0.02  # seconds between the recorded samples of a trajectory
APPROACH = 0.04  # metres before a grasp, and of a retreat
CLEARANCE = 0.035  # metres out of the slot where an insertion starts
LIFT = 0.04
CART_SPEED = 0.12  # m/s for straight segments
SPEED = 0.9  # fraction of the joint velocity and acceleration limits used
WAIT = 0.2
WAITS = 25
PLAN_TIME = 2.0  # seconds a free motion may search, per try


class UnreachableError(AtsgError):
    """An arm cannot reach a part's tray, its slot, or its tool rack: the CLI exits 1 with what was done."""


@dataclass(slots=True)
class _Span:
    """Where a slot is over ``[t0, t1)``: fixed at ``pose``, or carried by ``arm`` at ``rel`` from its TCP."""

    t0: float
    t1: float
    pose: Array | None
    arm: str | None = None
    rel: Array | None = None
    tool: float = 0.0


@dataclass(slots=True)
class _Arm:
    name: str
    q: Array
    tool: str
    t: float = 0.0
    times: list[float] = field(default_factory=list)
    qs: list[Array] = field(default_factory=list)
    held: str | None = None  # the root slot of the group carried

    def at(self, t: float) -> Array:
        if not self.times or t >= self.times[-1]:
            return self.q
        k = int(np.searchsorted(self.times, t))
        if k == 0:
            return self.qs[0]
        t0, t1 = self.times[k - 1], self.times[k]
        f = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
        return self.qs[k - 1] + (self.qs[k] - self.qs[k - 1]) * f


@dataclass(frozen=True, slots=True)
class Trajectories:
    """What the kinematic run made: per arm its samples, per slot its spans, the primitive log, motions."""

    dt: float
    arms: dict[str, tuple[tuple[float, ...], tuple[Array, ...]]]
    tools: dict[str, tuple[tuple[float, str], ...]]  # per arm: (time, tool mounted from then on)
    spans: dict[str, tuple[tuple[float, float, Array | None, str | None, Array | None], ...]]
    events: tuple[dict[str, Any], ...]  # grasp / join, in time order
    executed: dict[str, tuple[dict[str, Any], ...]]
    motions: tuple[dict[str, Any], ...]
    makespan: float


class Runner:
    """One kinematic run of ``plan`` in ``prep``'s cell (mutable; :func:`run` is the entry point)."""

    def __init__(self, graph: Atsg, plan: Plan, prep: Prepared, planner: str = "rrtconnect") -> None:
        self.prep, self.plan = prep, plan
        self.robot = prep.scene.robot
        self.world = World(prep.xml, prep.geometry, prep.cell.arm_names)
        self.planner = PLANNERS[planner]
        self.vmax = np.array(self.robot.max_velocity) * SPEED
        self.amax = np.array(self.robot.max_acceleration) * SPEED
        self.arms = {a.name: _Arm(a.name, np.array(p.home), a.start_tool)
                     for a, p in zip(prep.cell.arms, prep.scene.arms, strict=True)}
        for arm in self.arms.values():
            arm.times.append(0.0)
            arm.qs.append(arm.q)
        self.tools: dict[str, list[tuple[float, str]]] = {a: [(0.0, x.tool)] for a, x in self.arms.items()}
        self.slot_of = prep.assignment.slots
        self.spans: dict[str, list[_Span]] = {s: [_Span(0.0, math.inf, p)] for s, p in prep.starts.items()}
        self.members: dict[str, set[str]] = {s.id: {s.id} for s in prep.geometry.slots}
        self.placed: set[str] = set(prep.layout.stations)
        self.events: list[dict[str, Any]] = []
        self.executed: dict[str, list[dict[str, Any]]] = {a: [] for a in self.arms}
        self.motions: list[dict[str, Any]] = []
        self.delay = 0.0
        self.grasp: dict[str, Array] = {}  # per arm: the TCP pose relative to the held root, while held
        self.approach = self._approach_axes()

    # --- the state of the cell at a time -------------------------------------------------------------

    def _approach_axes(self) -> dict[str, Array]:
        g = self.prep.geometry
        out = {}
        for s in g.slots:
            if s.parent is None:
                out[s.id] = np.array([0.0, 0.0, 1.0])
                continue
            p = g.slot(s.parent)
            rot = self.prep.layout.stations[p.id][:3, :3] @ p.matrix[:3, :3].T
            out[s.id] = rot @ np.array(s.axis)
        return out

    def _tcp(self, arm: str, q: Array, tool: str | None = None) -> Array:
        place = self.prep.scene.arm(arm)
        length = self.prep.scene.tools[tool or self.arms[arm].tool]
        return tool_pose(self.robot, place.base, length, q)

    def part_poses(self, t: float, override: dict[str, Array] | None = None) -> dict[str, Array]:
        """Return every slot's world pose at time ``t`` (``override``: the arms' joints to use instead)."""
        out: dict[str, Array] = {}
        for sid, spans in self.spans.items():
            span = next((s for s in reversed(spans) if s.t0 <= t), spans[0])
            if span.arm is None:
                assert span.pose is not None
                out[sid] = span.pose
            else:
                assert span.rel is not None
                q = override[span.arm] if override and span.arm in override else self.arms[span.arm].at(t)
                out[sid] = self._tcp(span.arm, q, self._tool_at(span.arm, t)) @ span.rel
        return out

    def _tool_at(self, arm: str, t: float) -> str:
        return next(tool for t0, tool in reversed(self.tools[arm]) if t0 <= t)

    def state(self, t: float, q: dict[str, Array] | None = None) -> State:
        qs = {a: (q[a] if q and a in q else x.at(t)) for a, x in self.arms.items()}
        tools = {a: self._tool_at(a, t) for a in self.arms}
        return State(qs, tools, self.part_poses(t, q))

    # --- checks -------------------------------------------------------------------------------------

    def _moving(self, arm: str) -> np.ndarray:
        held = self.members[self.arms[arm].held] if self.arms[arm].held else set()
        return self.world.mask([f"arm/{arm}/", f"tool/{arm}/", *(f"part/{s}" for s in held)])

    def _allowed(self, arm: str, touching: set[str]) -> list[tuple[np.ndarray, np.ndarray]]:
        """Pairs allowed now: the arm's tool with ``touching`` (and the group it holds), that group with
        ``touching`` (the assembly it is joined to)."""
        a = self.arms[arm]
        held = self.members[a.held] if a.held else set()
        tool = self.world.mask([f"tool/{arm}/"])
        group = self.world.mask([f"part/{s}" for s in held])
        other = self.world.mask([f"part/{s}" for s in touching])
        return [(tool, group | other), (group, other)]

    def _clear(self, arm: str, t: float, q: Array, touching: set[str], alone: bool = False) -> bool:
        """Whether ``q`` is collision-free at ``t``; ``alone``: leaving the other arms out (they move on)."""
        ignore = self.world.mask([f"{k}/{o}/" for o in self.arms if o != arm for k in ("arm", "tool")]) \
            if alone else None
        hits = self.world.collisions(self.state(t, {arm: q}), self._moving(arm), self._allowed(arm, touching),
                                     self.placed, ignore=ignore)
        return not hits

    def _conflict(self, arm: str, t0: float, samples: list[tuple[float, Array]], touching: set[str]) -> float | None:
        """Return the first time (relative) at which ``samples`` started at ``t0`` collide with the cell as
        it moves then (the other arms on their trajectories), or None."""
        for t, q in samples[:: max(1, int(0.04 / DT))] + samples[-1:]:
            hits = self.world.collisions(self.state(t0 + t, {arm: q}), self._moving(arm),
                                         self._allowed(arm, touching), self.placed)
            if hits:
                return t
        return None

    # --- motions ------------------------------------------------------------------------------------

    def _free(self, arm: str, t0: float, goal: Array, what: str, touching: set[str]) -> float:
        """Plan a free motion to ``goal`` from ``t0`` (waiting first while the other arm stands in the way
        of the start or the goal), time it and record it; return its end."""
        a = self.arms[arm]
        start = a.q
        waited = 0
        while not (self._clear(arm, t0, goal, touching) and self._clear(arm, t0, start, touching)):
            if waited == WAITS * 4:
                raise UnreachableError(f"arm {arm}: {what}: the other arm stays in the way "
                                       f"({self._why(arm, t0, goal, touching)})")
            self._park_idle(arm, t0)
            waited += 1
            t0 += WAIT
            self._hold(arm, t0)
        path = self._path(arm, t0, start, goal, what, touching)
        if waited:
            self.motions[-1]["waited"] = round(waited * WAIT, 3)
        return self._go(arm, t0, path, False, touching)

    def _park_idle(self, arm: str, t: float) -> None:
        """Send every other arm that is idle at ``t`` (done with its primitives so far) and away from its
        home pose back home, so that ``arm`` can pass: the re-planning half of conflict resolution."""
        for name, other in self.arms.items():
            home = np.array(self.prep.scene.arm(name).home)
            if name == arm or other.t > t + 1e-9 or other.held or float(np.abs(other.q - home).max()) < 1e-3:
                continue
            self._hold(name, t)
            path = self._path(name, t, other.q, home, "park (out of the other arm's way)", set())
            other.t = self._go(name, t, path, False, set())
            self._hold(name, other.t)

    def _path(self, arm: str, t0: float, start: Array, goal: Array, what: str, touching: set[str]) -> list[Array]:
        lo, hi = search_box(self.robot, start, goal)
        others = [a.at(t0) for a in self.arms.values() if a.name != arm]
        frozen = [{x.name: x.at(t0) for x in self.arms.values() if x.name != arm}]
        retries = 0
        t_plan = 0.0
        for attempt in range(3):
            def valid(q: Array, frozen: list[dict[str, Array]] = frozen) -> bool:
                return all(self._clear_with(arm, t0, q, touching, f) for f in frozen)
            t = time.perf_counter()
            planned = self.planner(valid, start, goal, lo, hi, PLAN_TIME)
            t_plan += time.perf_counter() - t
            if planned is not None:
                self.motions.append({"arm": arm, "what": what, "planner": "rrtconnect",
                                     "planning_time": round(t_plan, 4), "retries": retries})
                return list(planned.path)
            retries += 1
            if attempt == 1 and others:
                frozen = [{x.name: x.at(t0 + k * 0.5) for x in self.arms.values() if x.name != arm} for k in range(6)]
        raise UnreachableError(f"arm {arm}: no collision-free path found for {what}")

    def _clear_with(self, arm: str, t: float, q: Array, touching: set[str], others: dict[str, Array]) -> bool:
        hits = self.world.collisions(self.state(t, {arm: q, **others}), self._moving(arm),
                                     self._allowed(arm, touching), self.placed)
        return not hits

    def _why(self, arm: str, t: float, q: Array, touching: set[str]) -> str:
        hits = self.world.collisions(self.state(t, {arm: q}), self._moving(arm), self._allowed(arm, touching),
                                     self.placed)
        return ", ".join(f"{c.a} with {c.b} {c.depth * 1000:.1f} mm" for c in hits[:2]) or "clear"

    def _ik(self, arm: str, target: Array, near: Array, t: float, touching: set[str]) -> Array | None:
        """Return the IK solution nearest ``near`` that is collision-free but for the other arms (which the
        free motion waits for), or None."""
        place = self.prep.scene.arm(arm)
        length = self.prep.scene.tools[self.arms[arm].tool]
        for q in solve(self.robot, place.base, length, target, near):
            if self._clear(arm, t, q, touching, alone=True):
                return q
        return None

    def _append(self, arm: str, t0: float, samples: list[tuple[float, Array]]) -> float:
        a = self.arms[arm]
        for t, q in samples[1:]:
            if t0 + t > a.times[-1] + 1e-9:
                a.times.append(t0 + t)
                a.qs.append(q)
        a.q = samples[-1][1]
        return t0 + samples[-1][0]

    def _go(self, arm: str, t0: float, path: list[Array], dense: bool, touching: set[str]) -> float:
        """Time ``path`` from ``t0``, wait while it conflicts with the other arms, record it; return its end."""
        samples = timed(path, self.vmax, self.amax, dense, CART_SPEED if dense else 0.0, 0.004 if dense else 0.0, DT)
        for k in range(WAITS + 1):
            hit = self._conflict(arm, t0, samples, touching) if len(self.arms) > 1 else None
            if hit is None:
                if k:
                    self.motions[-1]["waited"] = round(k * WAIT, 3) if self.motions else 0.0
                break
            if k == WAITS:
                raise UnreachableError(f"arm {arm}: still colliding with the other arm after waiting "
                                       f"{WAITS * WAIT:.0f} s")
            self._hold(arm, t0 + WAIT)
            t0 += WAIT
        return self._append(arm, t0, samples)

    def _hold(self, arm: str, until: float) -> None:
        a = self.arms[arm]
        if until > a.times[-1]:
            a.times.append(until)
            a.qs.append(a.q)

    # --- primitives ---------------------------------------------------------------------------------

    def _grasps(self, root: str) -> Iterator[Array]:
        """Yield TCP poses relative to the part ``root``: each face of its box, four turns about the tool."""
        lo, hi = self.prep.geometry.extent(self.prep.geometry.slot(root).type)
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
            place = target @ g
            out = place.copy()
            out[:3, 3] += axis * CLEARANCE
            held_before = a.held
            a.held = root
            self.grasp[arm] = g
            ok = True
            for pose, name in ((out, "the approach to the slot"), (place, "the slot")):
                if ok and self._ik(arm, pose, q_grasp, t, into) is None:
                    reasons.append(self._unreached(arm, pose, q_grasp, t, into, name))
                    ok = False
            a.held = held_before
            if ok:
                return g, q_pre, q_grasp
        raise UnreachableError(f"arm {arm} cannot reach part {root} (instance "
                               f"{self.prep.assignment.instance(root)}) at its tray and its slot: no grasp works "
                               f"(the best: {reasons[0] if reasons else 'the tool would point up from under it'})")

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
            self.spans[sid].append(_Span(t, math.inf, None, arm, np.linalg.inv(tcp) @ poses[sid]))
        self.events.append({"t": round(t, 4), "event": "grasp", "slot": root, "arm": arm,
                            "rel": rel_root.round(6).tolist()})

    def _join(self, arm: str, root: str, t: float) -> None:
        poses = self.part_poses(t)
        a = self.arms[arm]
        parent = self.prep.geometry.slot(root).parent
        for sid in self.members[root]:
            self.spans[sid][-1].t1 = t
            self.spans[sid].append(_Span(t, math.inf, poses[sid]))
        if parent is not None:
            self.members[parent] |= self.members[root]
        self.placed |= self.members[root]
        a.held = None
        self.events.append({"t": round(t, 4), "event": "join", "slot": root, "to": parent, "arm": arm})

    def primitive(self, arm: str, p: Primitive) -> None:
        a = self.arms[arm]
        start = max(a.t, seconds(p.start) + self.delay)
        self._hold(arm, start)
        t = start
        what = f"{p.kind.value} of {p.unit}"
        if p.kind is Kind.CHANGE_TOOL:
            rack = np.eye(4)
            rack[:3, :3] = np.diag([1.0, -1.0, -1.0])  # pointing down
            rack[:3, 3] = self.prep.scene.arm(arm).changer
            goal = self._ik(arm, rack, a.q, t, set())
            if goal is None:
                raise UnreachableError(f"arm {arm} cannot reach its tool rack at {list(rack[:3, 3])}")
            t = self._free(arm, t, goal, what, set())
            a.tool = p.tool
            self.tools[arm].append((t, p.tool))
        elif p.kind is Kind.PICK:
            root = self.slot_of[p.part_instance] if p.part_instance is not None else ""
            grasp, q_pre, q_grasp = self._choose_grasp(arm, root, t)
            group = self.members[root]
            t = self._free(arm, t, q_pre, what, group)
            path = straight(self.robot, self.prep.scene.arm(arm).base, self.prep.scene.tools[a.tool], a.q,
                            self.part_poses(t)[root] @ grasp)
            if path is None:
                raise UnreachableError(f"arm {arm} cannot approach part {root} in a straight line")
            t = self._go(arm, t, list(path), True, group)
            self._carry(arm, root, t, grasp)
            lift = self._tcp(arm, a.q)
            lift[2, 3] += LIFT
            path = straight(self.robot, self.prep.scene.arm(arm).base, self.prep.scene.tools[a.tool], a.q, lift)
            if path is None:
                raise UnreachableError(f"arm {arm} cannot lift part {root}")
            t = self._go(arm, t, list(path), True, group)
        elif p.kind is Kind.MOVE:
            root = a.held or ""
            parent = self.prep.geometry.slot(root).parent
            into = self.members.get(parent, set()) if parent else set()
            out = self.prep.targets[root] @ self.grasp[arm]
            out[:3, 3] += self.approach[root] * CLEARANCE
            goal = self._ik(arm, out, a.q, t, into)
            if goal is None:
                raise UnreachableError(f"arm {arm} cannot reach the slot of part {root}")
            t = self._free(arm, t, goal, what, into)
        elif p.kind is Kind.MOTION:
            root = a.held or ""
            parent = self.prep.geometry.slot(root).parent
            into = self.members.get(parent, set()) if parent else set()
            place = self.prep.targets[root] @ self.grasp[arm]
            spin = 2 * math.pi if p.motion == "screw" else 0.0
            if spin and a.q[5] + spin > self.robot.upper[5]:
                spin = -spin
            path = straight(self.robot, self.prep.scene.arm(arm).base, self.prep.scene.tools[a.tool], a.q, place,
                            spin=spin)
            if path is None:
                raise UnreachableError(f"arm {arm} cannot {p.motion} part {root} along its slot's axis")
            t = self._go(arm, t, list(path), True, into)
            self._join(arm, root, t)
        elif p.kind is Kind.RELEASE:
            back = self._tcp(arm, a.q)
            back[:3, 3] -= back[:3, 2] * APPROACH
            path = straight(self.robot, self.prep.scene.arm(arm).base, self.prep.scene.tools[a.tool], a.q, back)
            if path is None:
                raise UnreachableError(f"arm {arm} cannot retreat from {p.part}")
            root = self.slot_of.get(p.part_instance) if p.part_instance is not None else None
            touching = set(self.placed) if root is None else self.members[root] | set(self.placed)
            t = self._go(arm, t, list(path), True, touching)
        else:
            raise AtsgError(f"{what}: atsg sim does not simulate {p.kind.value!r} primitives (holding: arm)")
        end = max(t, seconds(p.end) + self.delay)
        self._hold(arm, end)
        if t > seconds(p.end) + self.delay + 1e-9:
            self.delay += t - (seconds(p.end) + self.delay)
        a.t = max(t, seconds(p.end) + self.delay)
        self._hold(arm, a.t)
        self.executed[arm].append({"kind": p.kind.value, "unit": p.unit, "part_instance": p.part_instance,
                                   "scheduled": [seconds(p.start), seconds(p.end)], "start": round(start, 4),
                                   "end": round(a.t, 4), "busy_until": round(t, 4)})

    def run(self) -> Trajectories:
        order = sorted(((p.start, i, lane.arm, p) for lane in self.plan.lanes for i, p in enumerate(lane.primitives)),
                       key=lambda x: (x[0], x[1]))
        for _, _, arm, p in order:
            self.primitive(arm, p)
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
