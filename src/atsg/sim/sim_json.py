"""``sim.json`` (schema ``atsg-sim/1``): what a simulated run did, for the verifier, the report and people.

    schema, product, cell, planner
    times: [s, ...]                           the instants the physics recorded (every 20 ms)
    arms: [{arm, q: [[6 joint angles], ...]}] the executed joint trajectory, one row per time
    reference: [{arm, times, q}]              the planned joint trajectory the actuators followed
    tools: {arm: [[t, tool], ...]}            the tool mounted from each time on
    events: [{t, event: grasp|join, slot, arm, to}]
    executed: {arm: [{kind, unit, part_instance, scheduled: [s, e], start, end, busy_until}]}
    parts: [{slot, instance, type, track: [[t, x, y, z, qw, qx, qy, qz], ...], final: [x..qz],
             error_mm, error_deg}]
    motions: [{arm, what, planner, planning_time, retries, waited}]
    assignment: {instance: slot}
    scene: {bodies, geoms, sites, meshes}      the cell's model for a 3D viewer (:mod:`.scene3d`)
    metrics: {scheduled_makespan, executed_makespan, max_position_error_mm, max_angle_error_deg, motions,
              motions_first_try, verified, planning_time_median, planning_time_p90, physics_real_time_factor,
              delay, waits}
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..plan.cell import seconds
from ..plan.timeline import Plan
from .cellmodel import Prepared
from .execute import Trajectories
from .geometry import matrix_to_quat
from .physics import Executed
from .scene3d import describe
from .verify import Verdict, pose_error

SCHEMA = "atsg-sim/1"


def _pose7(m: Any) -> list[float]:
    return [*np.round(m[:3, 3], 6).tolist(), *np.round(matrix_to_quat(m[:3, :3]), 6).tolist()]


def record(prep: Prepared, plan: Plan, traj: Trajectories, run: Executed, planner: str) -> dict[str, Any]:
    """Return sim.json's value, metrics but ``verified`` filled (see :func:`with_verdict`)."""
    types = {s.id: s.type for s in prep.geometry.slots}
    inst = {v: k for k, v in prep.assignment.slots.items()}
    parts: list[dict[str, Any]] = []
    for sid, track in run.tracks.items():
        mm, deg = pose_error(run.final[sid], prep.finals[sid])
        parts.append({"slot": sid, "instance": inst.get(sid), "type": types[sid], "track": track,
                      "final": _pose7(run.final[sid]), "error_mm": round(mm, 4), "error_deg": round(deg, 4)})
    times = sorted(m["planning_time"] for m in traj.motions)
    n = len(times)
    metrics = {
        "scheduled_makespan": seconds(plan.metrics.makespan),
        "executed_makespan": round(traj.makespan, 3),
        "max_position_error_mm": round(max((float(p["error_mm"]) for p in parts), default=0.0), 4),
        "max_angle_error_deg": round(max((float(p["error_deg"]) for p in parts), default=0.0), 4),
        "motions": n,
        "motions_first_try": sum(1 for m in traj.motions if m["retries"] == 0),
        "planning_time_median": round(times[n // 2], 4) if n else 0.0,
        "planning_time_p90": round(times[min(n - 1, int(0.9 * n))], 4) if n else 0.0,
        "physics_real_time_factor": round(run.simulated / run.wall, 2) if run.wall > 0 else 0.0,
        "delay": round(traj.makespan - seconds(plan.metrics.makespan), 3),
        "verified": None,
    }
    return {
        "schema": SCHEMA, "product": plan.product, "cell": plan.cell, "planner": planner,
        "times": list(run.times),
        "arms": [{"arm": a, "q": np.round(q, 5).tolist()} for a, q in run.q.items()],
        "reference": [{"arm": a, "times": [round(t, 4) for t in ts], "q": np.round(np.array(qs), 5).tolist()}
                      for a, (ts, qs) in traj.arms.items()],
        "tools": {a: [[round(t, 4), tool] for t, tool in v] for a, v in traj.tools.items()},
        "events": list(traj.events),
        "executed": {a: list(v) for a, v in traj.executed.items()},
        "parts": parts,
        "motions": list(traj.motions),
        "assignment": {str(k): v for k, v in sorted(prep.assignment.slots.items())},
        "metrics": metrics,
        "scene": describe(prep.xml),
    }


def with_verdict(value: dict[str, Any], verdict: Verdict) -> dict[str, Any]:
    """Return ``value`` with the verifier's result in it."""
    out = dict(value)
    out["metrics"] = {**value["metrics"], "verified": verdict.ok}
    out["verification"] = {"ok": verdict.ok, "violations": list(verdict.violations),
                           "states_checked": verdict.states_checked}
    return out
