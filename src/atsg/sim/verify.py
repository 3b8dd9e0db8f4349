"""The independent verifier of a simulated run (``atsg sim --verify``), like the plan validator for plans.

It reads only what the run recorded (``sim.json``: the executed joint angles, the tool timeline, each
part's track, the grasp and join events, the executed primitives) and what the inputs say (plan, cell,
geometry), never the planner's own state. The checks, in the order their violations are reported:

1. every primitive of ``plan.json`` was done, per arm in its order, one after another;
2. joint limits, and joint speeds (differences of the recorded angles) within the arm's limits (+5%);
3. at every recorded instant, no contact deeper than the tolerance outside the allowed ones: always the
   static ones (:class:`~atsg.sim.world.World`), a tool with the part (or sub-assembly) it picks from its
   pick to its release, that part and that tool with the assembly it is joined to from the motion to the
   release, and parts in their slots that the geometry lists as mates;
4. every part at the end within 1 mm and 1 degree of its slot in the finished product;
5. every ``screw`` turned about its own axis: throughout its motion primitive the tool's axis within
   3 degrees of the slot's axis (pointing into the slot) and its tool centre point within 1 mm of the
   line along that axis through where it started, while the tool turns at least 300 degrees about it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..plan.timeline import Plan
from .cellmodel import Prepared
from .geometry import matrix
from .motion import tool_pose
from .robot import Array, rotation_error
from .scene import approach_axes
from .world import State, World

POSITION_TOL = 0.001  # metres
ANGLE_TOL = 1.0  # degrees
SPEED_MARGIN = 1.05
SCREW_AXIS_TOL = 3.0  # degrees between the tool's axis and a screw slot's axis while it is driven
SCREW_LINE_TOL = 0.001  # metres the tool centre point may leave the screw's axis line
SCREW_TURN_MIN = 300.0  # degrees the tool turns about a screw's axis while driving it, at least


@dataclass(frozen=True, slots=True)
class Verdict:
    ok: bool
    violations: tuple[str, ...]
    states_checked: int
    errors: Mapping[str, tuple[float, float]]  # slot -> (mm, degrees)

    @property
    def max_position_error_mm(self) -> float:
        return max((e[0] for e in self.errors.values()), default=0.0)

    @property
    def max_angle_error_deg(self) -> float:
        return max((e[1] for e in self.errors.values()), default=0.0)


def pose_error(got: Array, want: Array) -> tuple[float, float]:
    """Return (millimetres, degrees) between two poses."""
    return (float(np.linalg.norm(got[:3, 3] - want[:3, 3])) * 1000.0, math.degrees(rotation_error(got, want)))


def _order(plan: Plan, executed: Mapping[str, Sequence[Mapping[str, Any]]]) -> list[str]:
    out: list[str] = []
    for lane in plan.lanes:
        done = list(executed.get(lane.arm, ()))
        want = [(p.kind.value, p.unit) for p in lane.primitives]
        got = [(e["kind"], e["unit"]) for e in done]
        if got != want:
            k = next((i for i, (a, b) in enumerate(zip(got, want, strict=False)) if a != b), min(len(got), len(want)))
            w = want[k] if k < len(want) else "nothing"
            g = got[k] if k < len(got) else "nothing"
            out.append(f"arm {lane.arm}: primitive {k + 1} of the plan is {w}, the run did {g}")
            continue
        for a, b in itertools.pairwise(done):
            if float(b["start"]) < float(a["end"]) - 1e-6 or float(a["end"]) < float(a["start"]):
                out.append(f"arm {lane.arm}: {b['kind']} of {b['unit']} starts before {a['kind']} of {a['unit']} ends")
                break
    return out


def _limits(prep: Prepared, times: Array, q: Mapping[str, Array]) -> list[str]:
    robot = prep.scene.robot
    lo, hi, vmax = np.array(robot.lower), np.array(robot.upper), np.array(robot.max_velocity) * SPEED_MARGIN
    out = []
    for arm, qs in q.items():
        bad = np.argwhere((qs < lo - 1e-3) | (qs > hi + 1e-3))
        if len(bad):
            k, j = bad[0]
            out.append(f"arm {arm}: joint {j + 1} at {qs[k, j]:.3f} rad at {times[k]:.2f} s, outside its limits")
        if len(qs) > 1:
            v = np.abs(np.diff(qs, axis=0)) / np.maximum(np.diff(times), 1e-9)[:, None]
            over = np.argwhere(v > vmax)
            if len(over):
                k, j = over[0]
                out.append(f"arm {arm}: joint {j + 1} turns at {v[k, j]:.2f} rad/s at {times[k]:.2f} s, over "
                           f"its limit {robot.max_velocity[j]:.2f} rad/s")
    return out


def _screws(prep: Prepared, plan: Plan, record: Mapping[str, Any], times: Array,
            q: Mapping[str, Array]) -> list[str]:
    """Check 5: each executed ``screw`` motion turned the tool about the screw slot's axis."""
    axes = approach_axes(prep.geometry, prep.layout.stations)
    slot_of = {int(k): v for k, v in record["assignment"].items()}
    tools = {a: sorted((float(t), tool) for t, tool in v) for a, v in record["tools"].items()}
    out = []
    for lane in plan.lanes:
        done = list(record["executed"].get(lane.arm, ()))
        place = prep.scene.arm(lane.arm)
        for p, e in zip(lane.primitives, done, strict=False):
            if p.kind.value != "motion" or p.motion != "screw" or p.part_instance is None:
                continue
            axis = axes[slot_of[p.part_instance]]
            t0, t1 = float(e["start"]), float(e["busy_until"])
            tool = next((x for t, x in reversed(tools[lane.arm]) if t <= t0 + 1e-9), tools[lane.arm][0][1])
            ks = np.flatnonzero((times >= t0 - 1e-9) & (times <= t1 + 1e-9))
            poses = [tool_pose(prep.scene.robot, place.base, prep.scene.tools[tool], q[lane.arm][k]) for k in ks]
            if not poses:
                continue
            tilt = max(math.degrees(math.acos(min(1.0, float(-m[:3, 2] @ axis)))) for m in poses)
            off = max(float(np.linalg.norm(np.cross(m[:3, 3] - poses[0][:3, 3], axis))) for m in poses)
            turn = sum(math.atan2(float(np.cross(a[:3, 0], b[:3, 0]) @ axis), float(a[:3, 0] @ b[:3, 0]))
                       for a, b in itertools.pairwise(poses))
            what = f"arm {lane.arm}: screw of {p.unit}"
            if tilt > SCREW_AXIS_TOL:
                out.append(f"{what}: the tool's axis is {tilt:.1f} degrees off the screw's axis")
            elif off > SCREW_LINE_TOL:
                out.append(f"{what}: the tool centre point leaves the screw's axis by {off * 1000:.1f} mm")
            elif abs(math.degrees(turn)) < SCREW_TURN_MIN:
                out.append(f"{what}: the tool turns {abs(math.degrees(turn)):.0f} degrees about the screw's axis")
    return out


def _track_at(track: Sequence[Sequence[float]], t: float, cache: dict[str, Any], sid: str) -> Array:
    k = cache.get(sid, 0)
    while k + 1 < len(track) and track[k + 1][0] <= t + 1e-9:
        k += 1
    cache[sid] = k
    row = track[k]
    return matrix(np.array(row[1:4], dtype=float), np.array(row[4:8], dtype=float))


def verify(prep: Prepared, plan: Plan, record: Mapping[str, Any]) -> Verdict:
    """Check a run's ``record`` (the value of sim.json) against ``plan`` in ``prep``'s cell."""
    violations = _order(plan, record["executed"])
    times = np.array(record["times"], dtype=float)
    q = {a["arm"]: np.array(a["q"], dtype=float) for a in record["arms"]}
    violations += _limits(prep, times, q)
    world = World(prep.xml, prep.geometry, prep.cell.arm_names)
    tracks = {p["slot"]: p["track"] for p in record["parts"]}
    tools = {a: sorted((float(t), tool) for t, tool in v) for a, v in record["tools"].items()}
    slot_of = {int(k): v for k, v in record["assignment"].items()}
    parents = {s.id: s.parent for s in prep.geometry.slots}
    joins = sorted((float(e["t"]), e["slot"], e["to"]) for e in record["events"] if e["event"] == "join")
    windows = []  # (t0, t1, arm, root, kind): held from pick to release; joined from motion to release
    for arm, done in record["executed"].items():
        by_unit: dict[str, dict[str, Mapping[str, Any]]] = {}
        for e in done:
            by_unit.setdefault(e["unit"], {})[e["kind"]] = e
        for prims in by_unit.values():
            if "pick" in prims and "release" in prims and prims["pick"].get("part_instance") is not None:
                root = slot_of[int(prims["pick"]["part_instance"])]
                windows.append((float(prims["pick"]["start"]), float(prims["release"]["end"]), arm, root, "held"))
                if "motion" in prims:
                    windows.append((float(prims["motion"]["start"]), float(prims["release"]["end"]), arm, root,
                                    "join"))
    cache: dict[str, Any] = {}
    checked = 0
    roots = set(prep.layout.stations)
    for k, t in enumerate(times):
        members: dict[str, set[str]] = {s.id: {s.id} for s in prep.geometry.slots}
        placed = set(roots)
        for tj, sid, to in joins:
            if tj <= t + 1e-9:
                placed |= members[sid]
                if to is not None:
                    members[to] |= members[sid]
        allowed = []
        carried = set()
        for t0, t1, arm, root, kind in windows:
            if not t0 - 1e-9 <= t <= t1 + 1e-9:
                continue
            tool = world.mask([f"tool/{arm}/"])
            group = world.mask([f"part/{s}" for s in members[root]])
            if kind == "held":
                allowed.append((tool, group))
                carried |= members[root]
            elif (parent := parents[root]) is not None:
                target = world.mask([f"part/{s}" for s in members[parent]])
                allowed += [(group, target), (tool, target)]
        tool_now = {a: next((tool for t0, tool in reversed(v) if t0 <= t + 1e-9), v[0][1]) for a, v in tools.items()}
        parts = {sid: _track_at(tr, t, cache, sid) for sid, tr in tracks.items()}
        state = State({a: qs[k] for a, qs in q.items()}, tool_now, parts)
        # What stands still cannot start colliding with what else stands still: between the first and the
        # last instant, only contacts touching an arm, a tool or a carried part can change.
        full = k == 0 or k == len(times) - 1
        moving = None if full else world.mask(["arm/", "tool/", *(f"part/{s}" for s in sorted(carried))])
        hits = world.collisions(state, moving, allowed, placed)
        checked += 1
        if hits:
            c = hits[0]
            violations.append(f"{c.a} collides with {c.b} ({c.depth * 1000:.1f} mm deep) at {t:.2f} s")
            break
    errors: dict[str, tuple[float, float]] = {}
    for p in record["parts"]:
        got = matrix(p["final"][:3], p["final"][3:7])
        errors[p["slot"]] = pose_error(got, prep.finals[p["slot"]])
    for sid, (mm, deg) in sorted(errors.items()):
        if mm > POSITION_TOL * 1000 or deg > ANGLE_TOL:
            violations.append(f"part {sid} ends {mm:.2f} mm and {deg:.2f} degrees from its slot")
    violations += _screws(prep, plan, record, times, q)
    return Verdict(not violations, tuple(violations), checked, errors)
