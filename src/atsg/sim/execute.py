"""A plan's timelines -> timed joint trajectories for every arm, each motion planned and checked.

The tasks of all arms (a task's pick, move, motion and release together; a tool change alone) are taken in
the order of their scheduled start. Each primitive becomes motions:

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
from collections.abc import Callable, Iterator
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
from .world import Contact, State, World

DT = 0.02  # seconds between the recorded samples of a trajectory
APPROACH = 0.03  # metres before a grasp, and of a retreat
CLEARANCE = 0.035  # metres out of the slot where an insertion starts
LIFT = 0.03
CART_SPEED = 0.25  # m/s for straight segments (accelerating at 8x that per second)
SPEED = 0.9  # fraction of the joint velocity and acceleration limits used
PLAN_TOLERANCE = 0.0003  # metres of penetration the planner tolerates (the verifier: 1 mm)
WAIT = 0.2
WAITS = 25
PLAN_TIME = 0.5  # seconds a free motion may search at its first try (TRY_TIME times that at the next)
TRY_TIME = (1, 4, 10)  # RRT-Connect stops on time, so a loaded machine needs the longer tries
RESOLUTION = 0.04  # radians between the checks along a planned edge (halved when the timed path collides)
MARGINS = (1.6, 3.2, 2 * math.pi)  # radians round start and goal searched, by try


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
    busy: float = 0.0  # the end of its last motion (it stands still from then until ``t``)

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
        self.world.tolerance = PLAN_TOLERANCE
        self.planner, self.planner_name = PLANNERS[planner], planner
        self.waits: list[dict[str, Any]] = []
        self.insertion: dict[str, tuple[Array, ...]] = {}  # per arm: the straight path into the slot, from MOVE
        self.motion_of = {u.id: u.motion for u in graph.units}
        self.parks = 0
        self._parking = False  # straight segments that waited for the other arm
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
        root = self.arms[arm].held
        held = self.members[root] if root else set()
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
        hits = self._checker(arm, t, touching)(q)
        return not (self._others_out(arm, hits) if alone else hits)

    def _conflict(self, arm: str, t0: float, samples: list[tuple[float, Array]],
                  touching: set[str]) -> tuple[float, list[Contact]] | None:
        """Return the first time (relative) at which ``samples`` started at ``t0`` collide with the cell as
        it moves then (the other arms on their trajectories), and the contacts; or None."""
        for t, q in samples:
            hits = self.world.collisions(self.state(t0 + t, {arm: q}), self._moving(arm),
                                         self._allowed(arm, touching), self.placed)
            if hits:
                return t, hits
        return None

    # --- motions ------------------------------------------------------------------------------------

    def _free(self, arm: str, t0: float, goal: Array, what: str, touching: set[str]) -> float:
        """Plan, time and record a free motion to ``goal`` from ``t0``; return its end.

        While the other arm stands in the way of the start or the goal, or its trajectory crosses the
        timed path, the arm waits (0.2 s at a time; an idle other arm is sent home); a crossing also makes
        the next try plan against every pose the other arm takes during the motion (a re-plan).
        """
        a = self.arms[arm]
        start = a.q
        waited, retries, fails, t_plan, resolution = 0.0, 0, 0, 0.0, RESOLUTION
        for _ in range(WAITS * 6):
            window = 0.0
            while self._clear(arm, t0, goal, touching) and self._clear(arm, t0, start, touching):
                planned, took = self._plan(arm, t0, start, goal, touching, window, MARGINS[min(fails, 2)],
                                           resolution)
                t_plan += took
                if planned is None and window > 0:
                    break  # no way round the other arm's sweep: wait instead
                if planned is None:
                    retries, fails = retries + 1, fails + 1
                    if fails == len(MARGINS):  # last resort: by way of the home pose, two easier motions
                        planned, took = self._via_home(arm, t0, start, goal, touching, resolution)
                        t_plan += took
                        if planned is not None:
                            samples = timed(planned, self.vmax, self.amax, False, dt=DT)
                            if self._conflict(arm, t0, samples, touching) is None:
                                self.motions.append({"arm": arm, "what": what, "planner": self.planner_name,
                                                     "planning_time": round(t_plan, 4), "retries": retries,
                                                     "waited": round(waited, 3), "via": "home"})
                                return self._append(arm, t0, samples)
                    if fails >= len(MARGINS):
                        alone, took = self._plan(arm, t0, start, goal, touching, 0.0, MARGINS[-1], resolution, True)
                        t_plan += took
                        if alone is None:
                            raise UnreachableError(f"arm {arm}: no collision-free path found for {what}")
                        fails = 1  # a way exists without the other arm: wait for it to move on
                        break
                    continue
                samples = timed(planned, self.vmax, self.amax, False, dt=DT)
                hit = self._conflict(arm, t0, samples, touching)
                if hit is None:
                    self.motions.append({"arm": arm, "what": what, "planner": self.planner_name,
                                         "planning_time": round(t_plan, 4), "retries": retries,
                                         "waited": round(waited, 3)})
                    return self._append(arm, t0, samples)
                retries += 1
                still = all(o.times[-1] <= t0 + 1e-9 for o in self.arms.values() if o.name != arm)
                if self._parking or still or self._static(arm, hit):  # missed between checks: check finer
                    resolution /= 2
                    if resolution >= RESOLUTION / 8:
                        continue
                    self._static_conflict(arm, what, t0, hit)
                    resolution = RESOLUTION
                    break  # the other arm it keeps meeting stands still: wait for its next motion
                if window > 0:
                    break  # re-planned round the other arm and still crossing it: wait
                window = samples[-1][0]  # re-plan against the other arm's poses over the motion's time
            self._park_idle(arm, t0)
            t0 += WAIT
            waited += WAIT
            self._hold(arm, t0)
        raise UnreachableError(f"arm {arm}: {what}: the other arm stays in the way "
                               f"({self._why(arm, t0, goal, touching)})")

    def _via_home(self, arm: str, t0: float, start: Array, goal: Array, touching: set[str],
                  resolution: float) -> tuple[list[Array] | None, float]:
        """Return a free path from ``start`` to the arm's home pose and on to ``goal`` (two plans), or None."""
        home = np.array(self.prep.scene.arm(arm).home)
        first, took1 = self._plan(arm, t0, start, home, touching, 0.0, MARGINS[1], resolution)
        if first is None:
            return None, took1
        second, took2 = self._plan(arm, t0, home, goal, touching, 0.0, MARGINS[1], resolution)
        return (None if second is None else first + second[1:]), took1 + took2

    def _static(self, arm: str, hit: tuple[float, list[Contact]]) -> bool:
        """Whether a conflict involves no other arm (waiting would not resolve it)."""
        return not any(c.a.split("/")[1:2] == [o] or c.b.split("/")[1:2] == [o] for c in hit[1]
                       for o in self.arms if o != arm)

    def _static_conflict(self, arm: str, what: str, t0: float, hit: tuple[float, list[Contact]]) -> None:
        """Raise when a conflict involves no other arm: waiting would not resolve it."""
        if self._static(arm, hit):
            c = hit[1][0]
            raise UnreachableError(f"arm {arm}: {what}: {c.a} would collide with {c.b} ({c.depth * 1000:.1f} mm) "
                                   f"at {t0 + hit[0]:.2f} s")

    def _park_idle(self, arm: str, t: float) -> None:
        """Send every other arm that stands idle at ``t`` (its last motion done, holding nothing) away from
        its home pose back home, so that ``arm`` can pass: the re-planning half of conflict resolution."""
        if self._parking:
            return
        for name, other in self.arms.items():
            home = np.array(self.prep.scene.arm(name).home)
            if name == arm or other.busy > t + 1e-9 or other.held or float(np.abs(other.q - home).max()) < 1e-3:
                continue
            saved = (list(other.times), list(other.qs), other.q, other.busy, len(self.motions))
            while other.times[-1] > t:  # it only stands there until its next primitive: go home instead
                other.times.pop()
                other.qs.pop()
            self._hold(name, t)
            self._parking = True  # the arm it makes way for stands still: nothing to wait for
            try:
                other.t = max(other.t, self._free(name, t, home, "park (out of the other arm's way)", set()))
                self.parks += 1
            except UnreachableError:  # no way home from there: it stays, and the other arm waits on
                other.times, other.qs, other.q, other.busy = saved[0], saved[1], saved[2], saved[3]
                del self.motions[saved[4]:]
            finally:
                self._parking = False
            self._hold(name, other.t)

    def _path(self, arm: str, t0: float, start: Array, goal: Array, what: str, touching: set[str]) -> list[Array]:
        """Return a free path (for parking an idle arm, which nothing waits for)."""
        planned, took = self._plan(arm, t0, start, goal, touching, 0.0)
        if planned is None:
            raise UnreachableError(f"arm {arm}: no collision-free path found for {what}")
        self.motions.append({"arm": arm, "what": what, "planner": self.planner_name, "planning_time": round(took, 4),
                             "retries": 0, "waited": 0.0})
        return planned

    def _plan(self, arm: str, t0: float, start: Array, goal: Array, touching: set[str],
              window: float, margin: float = 1.6, resolution: float = 0.04,
              alone: bool = False) -> tuple[list[Array] | None, float]:
        """Return a planner's path against the other arms as they stand at ``t0`` (and, with ``window``,
        at every quarter second of the ``window`` seconds after it where they leave start and goal free),
        searching ``margin`` radians round start and goal; and the seconds it took."""
        lo, hi = search_box(self.robot, start, goal, margin)
        frozen = [{x.name: x.at(t0 + k * 0.25) for x in self.arms.values() if x.name != arm}
                  for k in range(int(window / 0.25) + 1)]
        checks = [self._checker(arm, t0, touching, f) for f in frozen]
        checks = [c for c in checks if alone or (not c(start) and not c(goal))] or checks[:1]

        def valid(q: Array) -> bool:
            if alone:
                return not self._others_out(arm, checks[0](q))
            return not any(c(q) for c in checks)

        t = time.perf_counter()
        planned = self.planner(valid, start, goal, lo, hi, PLAN_TIME * TRY_TIME[MARGINS.index(margin)], resolution)
        return (None if planned is None else list(planned.path)), time.perf_counter() - t

    def _checker(self, arm: str, t: float, touching: set[str],
                 others: dict[str, Array] | None = None) -> Callable[[Array], list[Contact]]:
        """Return the collision test of ``arm`` at joints ``q`` at time ``t`` (the other arms as they are
        then, or at ``others``): what does not move with ``arm`` is posed once, here."""
        base = self.state(t, others)
        moving, allowed = self._moving(arm), self._allowed(arm, touching)
        a = self.arms[arm]
        carried = []
        if a.held:
            for sid in self.members[a.held]:
                span = self.spans[sid][-1]
                if span.arm == arm and span.rel is not None:
                    carried.append((sid, span.rel))
        tool = self.prep.scene.tools[base.tools[arm]]
        place = self.prep.scene.arm(arm)
        placed = frozenset(self.placed)

        def check(q: Array) -> list[Contact]:
            parts = dict(base.parts)
            if carried:
                tcp = tool_pose(self.robot, place.base, tool, q)
                for sid, rel in carried:
                    parts[sid] = tcp @ rel
            return self.world.collisions(State({**base.q, arm: q}, base.tools, parts), moving, allowed, placed)

        return check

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
        a.busy = t0 + samples[-1][0]
        return a.busy

    def _go(self, arm: str, t0: float, path: list[Array], dense: bool, touching: set[str], what: str) -> float:
        """Time ``path`` from ``t0``, wait while it conflicts with the other arms, record it; return its end."""
        samples = timed(path, self.vmax, self.amax, dense, CART_SPEED if dense else 0.0, 0.004 if dense else 0.0, DT)
        return self._go_timed(arm, t0, samples, touching, what)

    def _go_timed(self, arm: str, t0: float, samples: list[tuple[float, Array]], touching: set[str],
                  what: str) -> float:
        for k in range(3 * WAITS + 1):
            hit = self._conflict(arm, t0, samples, touching)
            if hit is None:
                if k:
                    self.waits.append({"arm": arm, "what": what, "waited": round(k * WAIT, 3)})
                break
            self._static_conflict(arm, what, t0, hit)
            if k == 3 * WAITS:
                raise UnreachableError(f"arm {arm}: {what}: still colliding with the other arm after waiting "
                                       f"{3 * WAITS * WAIT:.0f} s")
            self._park_idle(arm, t0)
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
            lift = grasp.copy()
            lift[2, 3] += LIFT
            if self._entry(arm, pre, grasp, t, group) is None or self._entry(arm, grasp, lift, t, group) is None:
                reasons.append("the straight approach or lift collides")
                continue
            place = target @ g
            out = place.copy()
            out[:3, 3] += axis * CLEARANCE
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

    def _entry(self, arm: str, pre: Array, final: Array, t: float, touching: set[str], spin: float = 0.0,
               near: Array | None = None) -> tuple[Array, tuple[Array, ...]] | None:
        """Return joints at ``pre`` and the straight path from there to ``final`` (turning by ``spin``),
        trying each IK branch at ``pre`` (nearest ``near`` first) until the whole path is collision-free
        but for the other arms; None when no branch is."""
        place = self.prep.scene.arm(arm)
        length = self.prep.scene.tools[self.arms[arm].tool]
        check = self._checker(arm, t, touching)
        for q in solve(self.robot, place.base, length, pre, self.arms[arm].q if near is None else near):
            path = straight(self.robot, place.base, length, q, final, spin=spin)
            if path is None:
                continue
            if all(not self._others_out(arm, check(x)) for x in path[::3] + path[-1:]):
                return q, path
        return None

    def _others_out(self, arm: str, hits: list[Contact]) -> list[Contact]:
        return [c for c in hits if not any(x.split("/")[0] in ("arm", "tool") and x.split("/")[1] != arm
                                           for x in (c.a, c.b))]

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
            grasp, _, _ = self._choose_grasp(arm, root, t)
            group = self.members[root]
            at = self.part_poses(t)[root] @ grasp
            pre = at.copy()
            pre[:3, 3] -= at[:3, 2] * APPROACH
            entry = self._entry(arm, pre, at, t, group)
            if entry is None:
                raise UnreachableError(f"arm {arm} cannot approach part {root} in a straight line")
            t = self._free(arm, t, entry[0], what, group)
            t = self._go(arm, t, list(entry[1]), True, group, what)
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
            out[:3, 3] += self.approach[root] * CLEARANCE
            found = None
            for spin in ((2 * math.pi, -2 * math.pi) if p.unit and self.motion_of.get(p.unit) == "screw" else (0.0,)):
                found = self._entry(arm, out, place, t, into, spin)
                if found is not None:
                    break
            if found is None:
                raise UnreachableError(f"arm {arm} cannot reach the slot of part {root} "
                                       f"(instance {self.prep.assignment.instance(root)}) along its axis")
            self.insertion[arm] = found[1]
            t = self._free(arm, t, found[0], what, set())  # only the insertion may touch the assembly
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
            if path is None:
                raise UnreachableError(f"arm {arm} cannot retreat clear of {p.part} ({done})")
            t = self._go(arm, t, list(path), True, touching, what)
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
