"""A UR3e-like arm: UR's published DH parameters and joint limits, forward and analytic inverse kinematics.

This is kinematically a UR3e (the DH table Universal Robots publishes for it), not UR's meshes: the links
are drawn and collision-checked as capsules (:mod:`atsg.sim.mjcf`). Frames follow the standard DH
convention ``T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; :func:`fk` returns the flange (tool0) pose in the
arm's base frame. :func:`ik` solves the eight branches in closed form (shoulder left/right, elbow up/down,
wrist flipped or not; Hawkins' derivation for the UR family) and returns every solution within the joint
limits, each joint also tried at +-2 pi where the limit allows it (UR joints turn +-360 degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ArmModel:
    """An arm's kinematics and limits: DH ``d``, ``a``, ``alpha``; limits in rad, rad/s, rad/s^2."""

    name: str
    d: tuple[float, ...]
    a: tuple[float, ...]
    alpha: tuple[float, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    max_velocity: tuple[float, ...]
    max_acceleration: tuple[float, ...]
    link_radius: tuple[float, ...]  # the capsule radius of each link, for drawing and collisions

    @property
    def reach(self) -> float:
        return abs(self.a[1]) + abs(self.a[2]) + self.d[3] + self.d[5]


_TAU = 2 * math.pi
# UR3e (Universal Robots, "DH parameters for calculations of kinematics and dynamics"): metres and radians.
# Limits: +-360 degrees on every joint (the datasheet's wrist 3 turns without end; we keep it to +-360
# degrees too) but the elbow, kept to +-180 degrees (past that the forearm folds into the upper arm);
# 180 degrees/s on base, shoulder and elbow, 360 degrees/s on the wrists. The datasheet gives no joint
# acceleration limit; 8 rad/s^2 is our working value (an assumption, not UR's figure).
UR3E = ArmModel(
    name="ur3e",
    d=(0.15185, 0.0, 0.0, 0.13105, 0.08535, 0.0921),
    a=(0.0, -0.24355, -0.2132, 0.0, 0.0, 0.0),
    alpha=(math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0),
    lower=(-_TAU, -_TAU, -math.pi, -_TAU, -_TAU, -_TAU),
    upper=(_TAU, _TAU, math.pi, _TAU, _TAU, _TAU),
    max_velocity=(math.pi, math.pi, math.pi, _TAU, _TAU, _TAU),
    max_acceleration=(8.0,) * 6,
    link_radius=(0.045, 0.040, 0.034, 0.032, 0.032, 0.032),
)

ROBOTS: dict[str, ArmModel] = {"ur3e": UR3E}


def dh(q: float, d: float, a: float, alpha: float) -> Array:
    """Return the DH transform ``Rz(q) Tz(d) Tx(a) Rx(alpha)``."""
    cq, sq, ca, sa = math.cos(q), math.sin(q), math.cos(alpha), math.sin(alpha)
    return np.array([[cq, -sq * ca, sq * sa, a * cq],
                     [sq, cq * ca, -cq * sa, a * sq],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def frames(arm: ArmModel, q: Array | tuple[float, ...]) -> list[Array]:
    """Return the base frame and the frames 1..6 of ``q``, in the arm's base frame (seven 4x4 matrices)."""
    out = [np.eye(4)]
    for i in range(6):
        out.append(out[-1] @ dh(float(q[i]), arm.d[i], arm.a[i], arm.alpha[i]))
    return out


def fk(arm: ArmModel, q: Array | tuple[float, ...]) -> Array:
    """Return the flange pose (4x4) of joint angles ``q`` in the arm's base frame."""
    return frames(arm, q)[-1]


def rigid_inverse(m: Array) -> Array:
    """Return the inverse of the rigid transform ``m`` (rotation transposed)."""
    out = np.eye(4)
    out[:3, :3] = m[:3, :3].T
    out[:3, 3] = -(m[:3, :3].T @ m[:3, 3])
    return out


def _wrap(x: float) -> float:
    return (x + math.pi) % _TAU - math.pi


def _branches(arm: ArmModel, t: Array) -> list[list[float]]:
    d1, d4, d5, d6 = arm.d[0], arm.d[3], arm.d[4], arm.d[5]
    a2, a3 = arm.a[1], arm.a[2]
    p05 = t @ np.array([0.0, 0.0, -d6, 1.0])
    r = math.hypot(p05[0], p05[1])
    if r < abs(d4):
        return []
    psi = math.atan2(p05[1], p05[0])
    phi = math.acos(max(-1.0, min(1.0, d4 / r)))
    out: list[list[float]] = []
    for s1 in (1, -1):
        q1 = psi + s1 * phi + math.pi / 2
        c1, sn1 = math.cos(q1), math.sin(q1)
        c5 = (t[0, 3] * sn1 - t[1, 3] * c1 - d4) / d6
        if abs(c5) > 1.0 + 1e-9:
            continue
        base5 = math.acos(max(-1.0, min(1.0, c5)))
        for s5 in (1, -1):
            q5 = s5 * base5
            sn5 = math.sin(q5)
            if abs(sn5) < 1e-9:
                q6 = 0.0  # wrist singularity: q4 and q6 turn about one axis; any split is a solution
            else:
                inv = rigid_inverse(t)
                x, y = inv[:3, 0], inv[:3, 1]
                q6 = math.atan2((-x[1] * sn1 + y[1] * c1) / sn5, (x[0] * sn1 - y[0] * c1) / sn5)
            t01 = dh(q1, d1, 0.0, arm.alpha[0])
            t45 = dh(q5, d5, 0.0, arm.alpha[4])
            t56 = dh(q6, d6, 0.0, 0.0)
            t14 = rigid_inverse(t01) @ t @ rigid_inverse(t45 @ t56)
            px, py = t14[0, 3], t14[1, 3]  # frame 3's origin: frames 1-3 turn about parallel axes
            c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2 * a2 * a3)
            if abs(c3) > 1.0 + 1e-9:
                continue
            base3 = math.acos(max(-1.0, min(1.0, c3)))
            for s3 in (1, -1):
                q3 = s3 * base3
                q2 = math.atan2(py, px) - math.atan2(a3 * math.sin(q3), a2 + a3 * math.cos(q3))
                t13 = dh(q2, 0.0, a2, 0.0) @ dh(q3, 0.0, a3, 0.0)
                t34 = rigid_inverse(t13) @ t14
                q4 = math.atan2(t34[1, 0], t34[0, 0])
                out.append([_wrap(q1), _wrap(q2), _wrap(q3), _wrap(q4), _wrap(q5), _wrap(q6)])
    return out


def ik(arm: ArmModel, target: Array, near: Array | None = None, tol: float = 1e-6, first: bool = False) -> list[Array]:
    """Return the joint solutions reaching flange pose ``target`` (4x4, base frame), within the limits.

    Every branch found is checked by :func:`fk` (position within ``tol`` metres, orientation within
    ``tol`` radians) and dropped otherwise. With ``near``, each joint is shifted by whole turns to the
    value nearest ``near`` that the limits allow, and the solutions come sorted by distance to ``near``;
    ``first`` returns only the nearest that passes the check (a straight segment needs no other).
    """
    lo, hi = np.array(arm.lower), np.array(arm.upper)
    raw = np.array(_branches(arm, target))
    if not len(raw):
        return []
    if near is not None:
        raw = raw + _TAU * np.round((near - raw) / _TAU)
        raw = np.where(raw > hi, raw - _TAU, np.where(raw < lo, raw + _TAU, raw))
    keep = np.all((raw >= lo - 1e-9) & (raw <= hi + 1e-9), axis=1)
    cands = raw[keep]
    if near is not None and len(cands):
        cands = cands[np.argsort(np.abs(cands - near).max(axis=1), kind="stable")]
    sols: list[Array] = []
    for qa in cands:
        if any(float(np.abs(qa - s).max()) < 1e-7 for s in sols):
            continue
        got = fk(arm, qa)
        if np.linalg.norm(got[:3, 3] - target[:3, 3]) > tol or rotation_error(got, target) > tol:
            continue
        sols.append(qa)
        if first:
            break
    return sols


def rotation_error(a: Array, b: Array) -> float:
    """Return the angle (radians) of the rotation between the orientations of poses ``a`` and ``b``."""
    r = a[:3, :3].T @ b[:3, :3]
    return math.acos(max(-1.0, min(1.0, (float(np.trace(r)) - 1.0) / 2.0)))
