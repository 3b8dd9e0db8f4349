"""The cell as a MuJoCo model (MJCF text): table, trays, pedestals, tool racks, the arms, their tools, the parts.

Each arm is built from its DH table (:mod:`atsg.sim.robot`): body ``i`` turns about its own z by a hinge,
body ``i+1`` sits at ``Tz(d_i) Tx(a_i) Rx(alpha_i)`` in it, and each link is a capsule along that offset, so
the model is kinematically the arm and visually a capsule arm (not the maker's meshes). Every tool an arm
may carry hangs on its flange; the one mounted is switched on at run time (:func:`set_tool`). A gripper is
a palm and two fingers; a wrench or driver a shaft with a socket. The tool centre point is a site
``<arm>/tcp/<tool>``. Each part instance is a free body whose geoms are its shapes (meshes collided as
their hull); weld constraints, all off at first, tie a part to a tray, an arm's tool or an assembly root
(:mod:`atsg.sim.execute` switches them). Position actuators drive the joints; arm bodies are
gravity-compensated, as a UR controller compensates gravity itself.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .geometry import Geometry, matrix_to_quat
from .robot import ArmModel, Array
from .scene import Layout, Scene, lowest

TIMESTEP = 0.002
KP = 4000.0  # position gain (N m / rad): stiff enough that a carried part follows within a tenth of a mm
KV = 160.0


def _v(x: Sequence[float] | Array) -> str:
    return " ".join(f"{float(a):.6g}" for a in x)


def _pose_attrs(m: Array) -> str:
    return f'pos="{_v(m[:3, 3])}" quat="{_v(matrix_to_quat(m[:3, :3]))}"'


def _dh_offset(arm: ArmModel, i: int) -> Array:
    d, a, al = arm.d[i], arm.a[i], arm.alpha[i]
    ca, sa = math.cos(al), math.sin(al)
    return np.array([[1.0, 0, 0, a], [0, ca, -sa, 0], [0, sa, ca, d], [0, 0, 0, 1]])


def _tool_xml(arm: str, tool: str, length: float) -> list[str]:
    """Geoms of one tool on the flange (z out of the flange), and its TCP site at ``length``."""
    n = f"{arm}/tool/{tool}"
    out = [f'<site name="{arm}/tcp/{tool}" pos="0 0 {length:.4f}" size="0.004" rgba="1 0 0 0"/>']
    if tool == "gripper":
        out += [f'<geom name="{n}/palm" type="box" size="0.03 0.012 0.02" pos="0 0 0.02" rgba="0.3 0.3 0.35 1"/>',
                f'<geom name="{n}/finger0" type="box" size="0.005 0.008 {(length - 0.04) / 2:.4f}" '
                f'pos="0.022 0 {0.04 + (length - 0.04) / 2:.4f}" rgba="0.5 0.5 0.55 1"/>',
                f'<geom name="{n}/finger1" type="box" size="0.005 0.008 {(length - 0.04) / 2:.4f}" '
                f'pos="-0.022 0 {0.04 + (length - 0.04) / 2:.4f}" rgba="0.5 0.5 0.55 1"/>']
    else:
        radius = {"wrench": 0.010, "driver": 0.006}.get(tool, 0.012)
        out += [f'<geom name="{n}/body" type="cylinder" size="0.02 0.02" pos="0 0 0.02" rgba="0.3 0.3 0.35 1"/>',
                f'<geom name="{n}/shaft" type="cylinder" size="{radius:.4f} {(length - 0.04) / 2:.4f}" '
                f'pos="0 0 {0.04 + (length - 0.04) / 2:.4f}" rgba="0.6 0.55 0.3 1"/>']
    return out


def _arm_xml(scene: Scene, arm_index: int, tools: Sequence[str]) -> list[str]:
    robot, place = scene.robot, scene.arms[arm_index]
    name = place.name
    out = [f'<body name="{name}/base" {_pose_attrs(place.base)}>',
           f'<geom name="{name}/link0" type="cylinder" size="0.06 0.03" pos="0 0 0.03" rgba="0.2 0.4 0.7 1"/>']
    depth = 1
    for i in range(6):
        out.append(f'<body name="{name}/link{i + 1}" gravcomp="1">' if i == 0 else
                   f'<body name="{name}/link{i + 1}" {_pose_attrs(_dh_offset(robot, i - 1))} gravcomp="1">')
        out.append(f'<joint name="{name}/j{i + 1}" type="hinge" axis="0 0 1" range="{robot.lower[i]:.5f} '
                   f'{robot.upper[i]:.5f}" armature="0.05" damping="1"/>')
        off = _dh_offset(robot, i)[:3, 3]
        r = robot.link_radius[i]
        out.append(f'<inertial pos="{_v(off / 2)}" mass="{max(0.3, 2.0 - 0.3 * i):.2f}" diaginertia="0.01 0.01 0.01"/>')
        if float(np.linalg.norm(off)) > 1e-6:
            out.append(f'<geom name="{name}/link{i + 1}" type="capsule" fromto="0 0 0 {_v(off)}" size="{r:.4f}" '
                       f'rgba="0.75 0.78 0.82 1" contype="1" conaffinity="1"/>')
        else:
            out.append(f'<geom name="{name}/link{i + 1}" type="sphere" size="{r:.4f}" rgba="0.75 0.78 0.82 1"/>')
        depth += 1
    out.append(f'<body name="{name}/flange" {_pose_attrs(_dh_offset(robot, 5))} gravcomp="1">')
    out.append('<inertial pos="0 0 0.03" mass="0.3" diaginertia="0.001 0.001 0.001"/>')
    for tool in tools:
        out += _tool_xml(name, tool, scene.tools[tool])
    out.append("</body>")
    out += ["</body>"] * (depth - 1)
    out.append("</body>")
    return out


@dataclass(frozen=True, slots=True)
class PartBody:
    slot: str
    type: str


def build_mjcf(scene: Scene, tools: Mapping[str, Sequence[str]], geometry: Geometry, layout: Layout) -> str:
    """Return the MJCF text of the cell with every part of ``geometry`` at its start (tray or station)."""
    assets: list[str] = []
    for kind, shapes in geometry.parts.items():
        for k, s in enumerate(shapes):
            if s.kind == "mesh":
                assets.append(f'<mesh name="{kind}-{k}" vertex="{_v(np.array(s.vertices).ravel())}"/>')
    world: list[str] = ['<geom name="table" type="box" size="1 1 0.02" pos="0 0 -0.02" rgba="0.85 0.82 0.75 1"/>']
    for k, tray in enumerate(layout.trays):
        lo, hi = np.array(tray.low), np.array(tray.high)
        world.append(f'<geom name="tray/{tray.type}/{k}" type="box" size="{_v((hi - lo) / 2)}" '
                     f'pos="{_v((hi + lo) / 2)}" rgba="0.35 0.55 0.4 1"/>')
    for sid, st in layout.stations.items():
        x, y = st[0, 3], st[1, 3]
        h = lowest(geometry, sid, st)  # the pedestal's top: the root's lowest point
        world.append(f'<geom name="pedestal/{sid}" type="cylinder" size="0.008 {h / 2:.4f}" pos="{x:.4f} {y:.4f} '
                     f'{h / 2:.4f}" rgba="0.4 0.4 0.45 1"/>')
    for place in scene.arms:
        x, y, z = place.changer  # the tool centre point's place at a change: the rack stands below it
        world.append(f'<geom name="rack/{place.name}" type="box" size="0.03 0.05 0.005" pos="{x} {y} {z - 0.03}" '
                     f'rgba="0.5 0.4 0.3 1"/>')
    for i in range(len(scene.arms)):
        world += _arm_xml(scene, i, tools[scene.arms[i].name])
    starts = {**layout.starts, **layout.stations}
    for slot in geometry.slots:
        world.append(f'<body name="part/{slot.id}" {_pose_attrs(starts[slot.id])}>')
        world.append(f'<freejoint name="part/{slot.id}"/>')
        lo, hi = geometry.extent(slot.type)
        mass = max(0.005, float(np.prod(np.maximum(hi - lo, 0.005))) * 300.0)
        world.append(f'<inertial pos="{_v((lo + hi) / 2)}" mass="{mass:.4g}" diaginertia="{_v([mass * 1e-3] * 3)}"/>')
        for k, s in enumerate(geometry.parts[slot.type]):
            geom = (f'type="mesh" mesh="{slot.type}-{k}"' if s.kind == "mesh" else
                    f'type="{s.kind}" size="{_v(s.size)}"')
            world.append(f'<geom name="part/{slot.id}/{k}" {geom} pos="{_v(s.pos)}" quat="{_v(s.quat)}" '
                         f'rgba="0.93 0.62 0.25 1" mass="0"/>')
        world.append("</body>")
    actuators = [f'<position name="{p.name}/a{j + 1}" joint="{p.name}/j{j + 1}" kp="{KP}" kv="{KV}" '
                 f'ctrlrange="{scene.robot.lower[j]:.5f} {scene.robot.upper[j]:.5f}"/>'
                 for p in scene.arms for j in range(6)]
    welds = [f'<weld name="w/{slot.id}/{other}" body1="part/{slot.id}" body2="{other}" active="false" '
             f'solref="{2 * TIMESTEP} 1" solimp="0.999 0.9999 0.001"/>'
             for slot in geometry.slots for other in _weld_targets(scene, geometry, slot.id)]
    return "\n".join([
        '<mujoco model="atsg-cell">',
        f'<option timestep="{TIMESTEP}" integrator="implicitfast"><flag contact="disable"/></option>',
        '<compiler angle="radian" autolimits="true"/>',
        '<visual><global offwidth="960" offheight="720"/></visual>',
        "<default><geom contype=\"1\" conaffinity=\"1\" condim=\"3\"/></default>",
        "<asset>", *assets, "</asset>",
        "<worldbody>",
        '<light pos="0.3 0 1.5" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>',
        *world,
        "</worldbody>",
        "<actuator>", *actuators, "</actuator>",
        "<equality>", *welds, "</equality>",
        "</mujoco>"])


def _weld_targets(scene: Scene, geometry: Geometry, slot_id: str) -> list[str]:
    """The bodies a part may be welded to: the world (tray or pedestal), each arm's flange, each assembly root."""
    roots = sorted({s.parent for s in geometry.slots if s.parent is not None} - {slot_id})
    return ["world", *(f"{a.name}/flange" for a in scene.arms), *(f"part/{r}" for r in roots)]
