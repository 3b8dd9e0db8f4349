"""Executing the planned trajectories in MuJoCo: position actuators with velocity feed-forward, welded parts.

Every part is held by a weld constraint at all times: to the world where it waits (tray or pedestal), to
the arm's flange once grasped, to the root of its assembly once joined (a sub-assembly's parts ride on
their root, which the arm then carries). Each weld is switched on at the pose the bodies have at that
instant, so a part ends where the arm really put it: the physics, not the plan, decides its final pose.
The joints follow the planned references through position actuators (``kp``, ``kv``) with the reference
velocity fed forward; arm bodies are gravity-compensated as a UR controller does. Contact forces are off:
parts never rest on anything but their welds, and collisions are checked by the verifier on the recorded
states instead. Returns the recorded joint angles (every ``record`` seconds), each part's track (a sample
whenever it moved by 0.05 mm or 0.05 degrees) and the wall time, for the real-time factor.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np

from .cellmodel import Prepared
from .execute import Trajectories
from .mjcf import KV
from .robot import Array

SETTLE = 0.5  # seconds simulated after the last reference, holding it


@dataclass(frozen=True, slots=True)
class Executed:
    times: tuple[float, ...]
    q: dict[str, Array]  # per arm: (len(times), 6) recorded joint angles
    tracks: dict[str, list[list[float]]]  # per slot: [t, x, y, z, qw, qx, qy, qz] samples
    final: dict[str, Array]  # per slot: the 4x4 world pose at the end
    wall: float
    simulated: float


def _pose(data: mujoco.MjData, body: int) -> Array:
    m = np.eye(4)
    m[:3, :3] = data.xmat[body].reshape(3, 3)
    m[:3, 3] = data.xpos[body]
    return m


def simulate(prep: Prepared, traj: Trajectories, record: float = 0.02) -> Executed:
    """Run ``traj`` in physics; return what was recorded (see the module's docstring)."""
    model = mujoco.MjModel.from_xml_string(prep.xml)
    data = mujoco.MjData(model)
    dt = model.opt.timestep
    arms = list(traj.arms)
    qadr, dadr = {}, {}
    for a in arms:
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{a}/j{j + 1}") for j in range(6)]
        qadr[a] = np.array([model.jnt_qposadr[i] for i in ids])
        dadr[a] = np.array([model.jnt_dofadr[i] for i in ids])
    act = {a: np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{a}/a{j + 1}") for j in range(6)])
           for a in arms}
    end = traj.makespan + SETTLE
    steps = math.ceil(end / dt)
    grid = np.arange(steps + 1) * dt
    ref, vel = {}, {}
    for a in arms:
        at, qs = np.array(traj.arms[a][0]), np.array(traj.arms[a][1])
        ref[a] = np.stack([np.interp(grid, at, qs[:, j]) for j in range(6)], axis=1)
        vel[a] = np.gradient(ref[a], dt, axis=0)
        data.qpos[qadr[a]] = ref[a][0]
    mujoco.mj_forward(model, data)
    body = {s.id: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"part/{s.id}") for s in prep.geometry.slots}
    weld = {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, i): i for i in range(model.neq)}
    active: dict[str, int] = {}

    def attach(slot: str, other: str) -> None:
        if slot in active:
            data.eq_active[active[slot]] = 0
        i = weld[f"w/{slot}/{other}"]
        b2 = 0 if other == "world" else mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, other)
        rel = np.linalg.inv(_pose(data, body[slot])) @ _pose(data, b2)  # body2 in body1's frame
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rel[:3, :3]).ravel())
        model.eq_data[i, 0:3] = 0.0
        model.eq_data[i, 3:6] = rel[:3, 3]
        model.eq_data[i, 6:10] = quat
        model.eq_data[i, 10] = 1.0
        data.eq_active[i] = 1
        active[slot] = i

    for s in prep.geometry.slots:
        attach(s.id, "world")
    events = sorted(traj.events, key=lambda e: float(e["t"]))
    k_event = 0
    every = max(1, round(record / dt))
    times: list[float] = []
    rec: dict[str, list[Array]] = {a: [] for a in arms}
    tracks: dict[str, list[list[float]]] = {s: [] for s in body}
    last: dict[str, Array] = {}
    wall = time.perf_counter()
    for k in range(steps + 1):
        t = k * dt
        while k_event < len(events) and float(events[k_event]["t"]) <= t + 1e-9:
            e = events[k_event]
            for sid in [e["slot"]]:
                if e["event"] == "grasp":
                    attach(sid, f"{e['arm']}/flange")
                else:
                    attach(sid, "world" if e["to"] is None else f"part/{e['to']}")
            k_event += 1
        for a in arms:
            data.ctrl[act[a]] = ref[a][k]
            data.qfrc_applied[dadr[a]] = KV * vel[a][k]
        if k % every == 0:
            times.append(round(t, 4))
            for a in arms:
                rec[a].append(data.qpos[qadr[a]].copy())
            for sid, b in body.items():
                p = _pose(data, b)
                prev = last.get(sid)
                if prev is None or np.abs(p[:3, 3] - prev[:3, 3]).max() > 5e-5 or \
                        np.abs(p[:3, :3] - prev[:3, :3]).max() > 8.7e-4:
                    quat = np.zeros(4)
                    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(p[:3, :3]).ravel())
                    tracks[sid].append([round(t, 4), *np.round(p[:3, 3], 6).tolist(), *np.round(quat, 6).tolist()])
                    last[sid] = p
        mujoco.mj_step(model, data)
    wall = time.perf_counter() - wall
    mujoco.mj_forward(model, data)
    final = {sid: _pose(data, b) for sid, b in body.items()}
    return Executed(tuple(times), {a: np.array(v) for a, v in rec.items()}, tracks, final, wall, end)
