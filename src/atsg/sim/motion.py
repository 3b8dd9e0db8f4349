"""Joint paths: free motions by OMPL's RRT-Connect, straight Cartesian segments by analytic IK, and timing.

:data:`PLANNERS` names the free-motion planners (``rrtconnect``: OMPL's RRT-Connect in the arm's 6-D joint
space, its solution shortcut by OMPL's path simplifier). A planner takes a validity function of a joint
vector and returns a joint path from start to goal, or None. :func:`straight` follows a straight line of
the tool centre point (optionally turning about the tool axis, as a driver turns a screw) by IK at small
steps, keeping the branch (each step's solution nearest the last). :func:`timed` time-parameterises a path
under per-joint velocity and acceleration limits: a trapezoidal profile of the path parameter, through
each waypoint of a free path (stopping there) or along a whole dense straight segment at once.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .robot import ArmModel, Array, fk, ik, rigid_inverse

Valid = Callable[[Array], bool]
SEED = 1
CHECKS_PER_SECOND = 2000  # about what one core checks here; turns a planner's time limit into a budget
_seeded = False


@dataclass(frozen=True, slots=True)
class Planned:
    path: tuple[Array, ...]
    seconds: float  # planning time


def rrt_connect(valid: Valid, start: Array, goal: Array, lower: Array, upper: Array, time_limit: float,
                resolution: float = 0.04) -> Planned | None:
    """Return OMPL RRT-Connect's simplified path from ``start`` to ``goal`` (joint vectors), or None.

    The space is the box of joint values within ``lower``..``upper``; edges are checked every
    ``resolution`` radians (of the largest joint's move). The search stops after ``time_limit`` seconds'
    worth of validity checks (a deterministic budget); OMPL's simplifier then shortens it as far as it goes.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_ERROR)
    global _seeded
    if not _seeded:  # OMPL seeds every planner from one generator: the same seed, the same run
        ou.RNG.setSeed(SEED)
        _seeded = True
    n = len(start)
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    checks = [0]

    def check(state: object) -> bool:
        checks[0] += 1
        return valid(np.array([state[i] for i in range(n)]))  # type: ignore[index]

    ss.setStateValidityChecker(check)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(resolution / max(space.getMaximumExtent(), 1e-9))
    a, b = space.allocState(), space.allocState()
    for i in range(n):
        a[i], b[i] = float(start[i]), float(goal[i])
    ss.setStartAndGoalStates(a, b)
    ss.setPlanner(og.RRTConnect(si))
    t0 = time.perf_counter()
    # A budget of validity checks, not of seconds: the same problem gets the same path however loaded
    # the machine is (``time_limit`` is converted at CHECKS_PER_SECOND).
    budget = int(time_limit * CHECKS_PER_SECOND)
    solved = ss.solve(ob.PlannerTerminationCondition(lambda: checks[0] > budget))
    if not solved or not ss.haveExactSolutionPath():
        return None
    path = ss.getSolutionPath()
    og.PathSimplifier(si).simplifyMax(path)  # until it improves no more: no clock in it either
    states = path.getStates()
    path = tuple(np.array([s[i] for i in range(n)]) for s in states)
    return Planned(path, time.perf_counter() - t0)


def direct(valid: Valid, start: Array, goal: Array, resolution: float) -> bool:
    """Whether the straight joint segment from ``start`` to ``goal`` is valid, checked every ``resolution``
    of the joint vector's Euclidean distance (as OMPL checks an edge), from start to goal."""
    n = max(1, math.ceil(float(np.linalg.norm(goal - start)) / resolution))
    return all(valid(start + (goal - start) * (k / n)) for k in range(n + 1))


Planner = Callable[[Valid, Array, Array, Array, Array, float, float], "Planned | None"]
PLANNERS: dict[str, Planner] = {"rrtconnect": rrt_connect}


def search_box(arm: ArmModel, start: Array, goal: Array, margin: float = 1.6) -> tuple[Array, Array]:
    """Return the joint box a free motion searches: ``margin`` radians round start and goal, within limits.

    A UR joint turns +-360 degrees; searching all of it lets RRT-Connect wander into whole extra turns.
    """
    lo = np.maximum(np.array(arm.lower), np.minimum(start, goal) - margin)
    hi = np.minimum(np.array(arm.upper), np.maximum(start, goal) + margin)
    return lo, hi


def tool_pose(arm: ArmModel, base: Array, tool_length: float, q: Array) -> Array:
    """Return the world pose of the tool centre point (``tool_length`` along the flange's z)."""
    tcp = np.eye(4)
    tcp[2, 3] = tool_length
    return base @ fk(arm, q) @ tcp


def solve(arm: ArmModel, base: Array, tool_length: float, target: Array, near: Array,
          first: bool = False) -> list[Array]:
    """Return the joint solutions putting the tool centre point at world pose ``target``, nearest first."""
    tcp = np.eye(4)
    tcp[2, 3] = -tool_length
    return ik(arm, rigid_inverse(base) @ target @ tcp, near, first=first)


def _slerp_matrix(r0: Array, r1: Array, s: float) -> Array:
    rel = r0.T @ r1
    angle = math.acos(max(-1.0, min(1.0, (float(np.trace(rel)) - 1) / 2)))
    if angle < 1e-9:
        return r0
    axis = np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0], rel[1, 0] - rel[0, 1]])
    norm = float(np.linalg.norm(axis))
    if norm < 1e-9:  # a half turn: any axis perpendicular; take the eigenvector of rel for 1
        w, v = np.linalg.eigh((rel + rel.T) / 2)
        axis = v[:, int(np.argmax(w))]
    else:
        axis = axis / norm
    return r0 @ rotation(axis, angle * s)


def rotation(axis: Array, angle: float) -> Array:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.asarray(np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k), dtype=float)


def straight(arm: ArmModel, base: Array, tool_length: float, q0: Array, goal: Array, step: float = 0.004,
             spin: float = 0.0, max_jump: float = 0.25) -> tuple[Array, ...] | None:
    """Return the joint path moving the tool centre point from where ``q0`` puts it to ``goal`` in a
    straight line (``step`` metres apart), turning by ``spin`` radians about the tool axis on the way;
    None when IK fails or would jump between branches on the way."""
    start = tool_pose(arm, base, tool_length, q0)
    dist = float(np.linalg.norm(goal[:3, 3] - start[:3, 3]))
    n = max(2, math.ceil(dist / step), math.ceil(abs(spin) / 0.05))
    out = [q0]
    q = q0
    for k in range(1, n + 1):
        s = k / n
        m = np.eye(4)
        m[:3, :3] = _slerp_matrix(start[:3, :3], goal[:3, :3], s) @ rotation(np.array([0.0, 0, 1]), spin * s)
        m[:3, 3] = start[:3, 3] + (goal[:3, 3] - start[:3, 3]) * s
        sols = solve(arm, base, tool_length, m, q, first=True)
        if not sols or float(np.abs(sols[0] - q).max()) > max_jump:
            return None
        q = sols[0]
        out.append(q)
    return tuple(out)


def _trapezoid(length: float, v: float, a: float) -> float:
    """Return the time to cover ``length`` from rest to rest with speed ``v`` and acceleration ``a``."""
    if length <= 0:
        return 0.0
    if length >= v * v / a:
        return length / v + v / a
    return 2 * math.sqrt(length / a)


def _profile(u: float, total: float, v: float, a: float, t: float) -> float:
    """Return the distance covered at time ``t`` of a rest-to-rest trapezoid over ``total``."""
    if total <= 0:
        return 0.0
    ta = v / a
    if total < v * v / a:
        ta = math.sqrt(total / a)
        v = a * ta
    tf = _trapezoid(total, v, a)
    t = min(max(t, 0.0), tf)
    if t < ta:
        return 0.5 * a * t * t
    if t > tf - ta:
        r = tf - t
        return total - 0.5 * a * r * r
    return 0.5 * a * ta * ta + v * (t - ta)


def timed(path: Sequence[Array], vmax: Array, amax: Array, dense: bool, cart_speed: float = 0.0,
          step: float = 0.0, dt: float = 0.01) -> list[tuple[float, Array]]:
    """Return ``(t, q)`` samples every ``dt`` seconds (from t = 0) following ``path`` within the limits.

    A free path (``dense`` False) stops at each waypoint: per segment the path parameter runs a
    trapezoid whose speed and acceleration keep every joint within ``vmax`` and ``amax``. A dense
    straight segment runs one trapezoid over its equal steps (``step`` metres each; ``cart_speed`` caps
    the tool's speed), bounded by the largest joint change of any step.
    """
    pts = [np.asarray(p, dtype=float) for p in path]
    if len(pts) < 2:
        return [(0.0, pts[0])]
    if dense:
        deltas = np.abs(np.diff(np.array(pts), axis=0)).max(axis=0)  # per joint, the largest step
        v = float(np.min(vmax / np.maximum(deltas, 1e-12)))
        a = float(np.min(amax / np.maximum(deltas, 1e-12)))
        if cart_speed > 0 and step > 0:
            v = min(v, cart_speed / step)
            a = min(a, 8 * cart_speed / step)
        segments = [(0, len(pts) - 1, v, a)]
    else:
        segments = []
        for i in range(len(pts) - 1):
            d = np.abs(pts[i + 1] - pts[i])
            big = float(d.max())
            if big < 1e-12:
                continue
            segments.append((i, i + 1, float(np.min(vmax / np.maximum(d, 1e-12))),
                             float(np.min(amax / np.maximum(d, 1e-12)))))
    out: list[tuple[float, Array]] = [(0.0, pts[0])]
    t0 = 0.0
    for i0, i1, v, a in segments:
        total = float(i1 - i0)
        tf = _trapezoid(total, v, a)
        steps = max(1, math.ceil(tf / dt))
        for k in range(1, steps + 1):
            t = min(k * dt, tf)
            u = i0 + _profile(0.0, total, v, a, t)
            j = min(int(u), len(pts) - 2)
            f = u - j
            out.append((t0 + t, pts[j] + (pts[j + 1] - pts[j]) * f))
        t0 += tf
    return out
