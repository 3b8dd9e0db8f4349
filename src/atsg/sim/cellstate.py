"""The cell at every instant of a kinematic run: each arm's samples, each part's spans, the collision checks.

:class:`CellState` is the base of :class:`atsg.sim.execute.Runner` (whose modules add, in turn, the free
motions and their coordination, :mod:`.coordinate`; grasping and joining, :mod:`.grasp`; the primitives,
:mod:`.execute`). It holds what has been planned so far: per arm its timed joint samples and the tool it
carries, per part where it is over time (fixed, or carried at a pose relative to an arm's tool centre
point), and answers where everything is at a time and whether an arm's joints collide then.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import AtsgError
from ..model import Atsg
from ..plan.timeline import Plan
from .cellmodel import Prepared
from .motion import PLANNERS, tool_pose
from .robot import Array
from .scene import approach_axes
from .world import Contact, State, World

DT = 0.02  # seconds between the recorded samples of a trajectory
SPEED = 0.9  # fraction of the joint velocity and acceleration limits used
PLAN_TOLERANCE = 0.0003  # metres of penetration the planner tolerates (the verifier: 1 mm)


class UnreachableError(AtsgError):
    """An arm cannot reach a part's tray, its slot, or its tool rack: the CLI exits 1 with what was done."""


@dataclass(slots=True)
class Span:
    """Where a slot is over ``[t0, t1)``: fixed at ``pose``, or carried by ``arm`` at ``rel`` from its TCP."""

    t0: float
    t1: float
    pose: Array | None
    arm: str | None = None
    rel: Array | None = None
    tool: float = 0.0


@dataclass(slots=True)
class ArmState:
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


class CellState:
    """What a kinematic run of ``plan`` in ``prep``'s cell has planned so far, and the cell's state at any
    time (mutable; :class:`atsg.sim.execute.Runner` is the entry point)."""

    def __init__(self, graph: Atsg, plan: Plan, prep: Prepared, planner: str = "rrtconnect",
                 line_first: bool = True, reclaim: bool = True) -> None:
        self.prep, self.plan = prep, plan
        self.line_first = line_first  # a free motion tries the straight joint segment before the planner
        self.reclaim = reclaim  # a primitive starts when its arm and the schedule's order allow (else: shifted)
        self.finished: list[tuple[float, float, str]] = []  # (scheduled end, executed end, arm) of each primitive
        self.robot = prep.scene.robot
        self.world = World(prep.xml, prep.geometry, prep.cell.arm_names)
        self.world.tolerance = PLAN_TOLERANCE
        self.planner, self.planner_name = PLANNERS[planner], planner
        self.waits: list[dict[str, Any]] = []
        self.insertion: dict[str, tuple[Array, ...]] = {}  # per arm: the straight path into the slot, from MOVE
        self.inserted: dict[str, float] = {}  # per slot: how far out along its axis its insertion started
        self.motion_of = {u.id: u.motion for u in graph.units}
        self.parks = 0
        self._parking = False  # straight segments that waited for the other arm
        self.vmax = np.array(self.robot.max_velocity) * SPEED
        self.amax = np.array(self.robot.max_acceleration) * SPEED
        self.arms = {a.name: ArmState(a.name, np.array(p.home), a.start_tool)
                     for a, p in zip(prep.cell.arms, prep.scene.arms, strict=True)}
        for arm in self.arms.values():
            arm.times.append(0.0)
            arm.qs.append(arm.q)
        self.tools: dict[str, list[tuple[float, str]]] = {a: [(0.0, x.tool)] for a, x in self.arms.items()}
        self.slot_of = prep.assignment.slots
        self.spans: dict[str, list[Span]] = {s: [Span(0.0, math.inf, p)] for s, p in prep.starts.items()}
        self.members: dict[str, set[str]] = {s.id: {s.id} for s in prep.geometry.slots}
        self.placed: set[str] = set(prep.layout.stations)
        self.events: list[dict[str, Any]] = []
        self.executed: dict[str, list[dict[str, Any]]] = {a: [] for a in self.arms}
        self.motions: list[dict[str, Any]] = []
        self.delay = 0.0
        self.grasp: dict[str, Array] = {}  # per arm: the TCP pose relative to the held root, while held
        self.approach = approach_axes(prep.geometry, prep.layout.stations)
        self._embed: dict[tuple[str, frozenset[str]], float] = {}  # (root, assembly) -> its depth in the assembly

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
        it moves then (the other arms on their trajectories), and the contacts; or None.

        The path is checked at the instants physics records (every ``DT`` from 0; the verifier checks
        those), between the samples as the actuators follow them (linearly), and at its ends. The arm then
        stands at the last sample: that is checked too, until the other arms' planned motions end (an arm
        that stops in another's planned sweep would be hit there, and could not plan its next motion out
        of it)."""
        ts = np.array([t for t, _ in samples])
        qs = np.array([q for _, q in samples])
        end, rest = float(ts[-1]), qs[-1]
        horizon = max([end, *(o.busy - t0 for o in self.arms.values() if o.name != arm)])
        grid = [k * DT - t0 for k in range(math.floor(t0 / DT + 1e-9) + 1, math.floor((t0 + horizon) / DT) + 1)]
        points = [(0.0, qs[0])]
        points += [(g, np.array([np.interp(g, ts, qs[:, j]) for j in range(qs.shape[1])]) if g < end else rest)
                   for g in grid]
        points.append((end, rest))
        for t, q in sorted(points, key=lambda x: x[0]):
            hits = self.world.collisions(self.state(t0 + t, {arm: q}), self._moving(arm),
                                         self._allowed(arm, touching), self.placed)
            if hits:
                return min(t, end), hits
        return None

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

    def _others_out(self, arm: str, hits: list[Contact]) -> list[Contact]:
        return [c for c in hits if not any(x.split("/")[0] in ("arm", "tool") and x.split("/")[1] != arm
                                           for x in (c.a, c.b))]

    def _append(self, arm: str, t0: float, samples: list[tuple[float, Array]]) -> float:
        a = self.arms[arm]
        for t, q in samples[1:]:
            if t0 + t > a.times[-1] + 1e-9:
                a.times.append(t0 + t)
                a.qs.append(q)
        a.q = samples[-1][1]
        a.busy = t0 + samples[-1][0]
        return a.busy

    def _hold(self, arm: str, until: float) -> None:
        a = self.arms[arm]
        if until > a.times[-1]:
            a.times.append(until)
            a.qs.append(a.q)
