"""Parallel (axonometric) projection, as flat-pack manuals draw: a view angle and a scale per step.

The camera looks from ``azimuth`` (degrees about z, 0 = from +x) and ``elevation`` (degrees above the
horizon) at the origin; ``scale`` is output pixels per millimetre and ``(cx, cy)`` the pixel the origin
falls on. Screen y grows downwards; depth grows towards the viewer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .geometry import Array


@dataclass(frozen=True, slots=True)
class Camera:
    azimuth: float
    elevation: float
    scale: float = 1.0
    cx: float = 0.0
    cy: float = 0.0

    def axes(self) -> Array:
        """Return the 3x3 matrix whose rows are the screen right, screen up and towards-viewer axes."""
        a, e = math.radians(self.azimuth), math.radians(self.elevation)
        view = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
        right = np.array([-math.sin(a), math.cos(a), 0.0])
        up = np.cross(view, right)
        return np.stack([right, up, view])

    def project(self, points: Array) -> Array:
        """Return ``(N, 3)`` rows ``(x, y, depth)``: pixel coordinates and depth (mm, larger is nearer)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        cam = pts @ self.axes().T
        out = np.empty_like(cam)
        out[:, 0] = cam[:, 0] * self.scale + self.cx
        out[:, 1] = -cam[:, 1] * self.scale + self.cy
        out[:, 2] = cam[:, 2]
        return out

    def point(self, p: Array) -> tuple[float, float]:
        """Return the pixel of one 3D point."""
        q = self.project(np.asarray(p, dtype=float))[0]
        return float(q[0]), float(q[1])

    def fitted(self, points: Array, box: tuple[float, float, float, float], fill: float = 0.9) -> Camera:
        """Return this view scaled and centred so that ``points`` fill ``fill`` of the pixel ``box``
        (x1, y1, x2, y2) along its tighter side."""
        unit = replace(self, scale=1.0, cx=0.0, cy=0.0).project(points)
        lo, hi = unit[:, :2].min(axis=0), unit[:, :2].max(axis=0)
        span = np.maximum(hi - lo, 1e-6)
        bw, bh = box[2] - box[0], box[3] - box[1]
        scale = fill * min(bw / span[0], bh / span[1])
        mid = (lo + hi) / 2 * scale
        return replace(self, scale=float(scale), cx=float((box[0] + box[2]) / 2 - mid[0]),
                       cy=float((box[1] + box[3]) / 2 - mid[1]))

    def at_scale(self, scale: float, points: Array, centre: tuple[float, float]) -> Camera:
        """Return this view at ``scale`` with the middle of ``points`` on the pixel ``centre``."""
        unit = replace(self, scale=1.0, cx=0.0, cy=0.0).project(points)
        mid = (unit[:, :2].min(axis=0) + unit[:, :2].max(axis=0)) / 2 * scale
        return replace(self, scale=float(scale), cx=float(centre[0] - mid[0]), cy=float(centre[1] - mid[1]))
