"""The collision checker: the cell's MuJoCo model with contacts on, posed by value, and the contacts that count.

:class:`World` compiles the MJCF of :mod:`atsg.sim.mjcf` once and poses it from a :class:`State` (each arm's
joints and tool, each part's world pose). :meth:`World.collisions` runs MuJoCo's collision detection and
returns the contacts deeper than ``tol`` between owners that may not touch. Always allowed: an arm's
neighbouring links (two joints apart or less), an arm's base on the table, static things among themselves
(table, trays, pedestals, racks), a part resting on a tray or on its pedestal, and two parts that the
geometry lists as ``mates`` when both are in their slots. Each call adds its context's pairs (a part held by
a tool, a part being joined to its assembly) as ``allowed`` owner groups. Owners are strings:
``arm/<arm>/<link>``, ``tool/<arm>``, ``part/<slot>``, ``tray/<type>``, ``pedestal/<slot>``, ``rack/<arm>``,
``table``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .geometry import Geometry
from .robot import Array

TOLERANCE = 0.001  # metres of penetration below which shapes only touch (hull facets, resting parts)


@dataclass(frozen=True, slots=True)
class State:
    """One instant of the cell: joint angles and mounted tool per arm, world pose per part slot."""

    q: Mapping[str, Array]
    tools: Mapping[str, str]
    parts: Mapping[str, Array] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class Contact:
    a: str
    b: str
    depth: float  # metres of penetration


def _owner(name: str) -> str:
    parts = name.split("/")
    if parts[0] == "part":
        return f"part/{parts[1]}"
    if len(parts) >= 2 and parts[1].startswith("link"):
        return f"arm/{parts[0]}/{parts[1]}"
    if len(parts) >= 3 and parts[1] == "tool":
        return f"tool/{parts[0]}/{parts[2]}"
    return name


class World:
    """A posable copy of the cell's model for collision queries (not thread-safe: one MjData)."""

    def __init__(self, xml: str, geometry: Geometry, arms: Sequence[str]) -> None:
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.model.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.arms = tuple(arms)
        self.qadr = {a: np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{a}/j{j + 1}")]
                                  for j in range(6)]) for a in arms}
        self.padr = {s.id: int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"part/{s.id}")])
                     for s in geometry.slots}
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m.ngeom)]
        self.owners = [_owner(n) for n in names]
        self.owner_ids: dict[str, np.ndarray] = {}
        for g, o in enumerate(self.owners):
            self.owner_ids.setdefault(o, np.zeros(m.ngeom, dtype=bool))[g] = True
        self.tool_geoms = {(a, t): np.array([g for g, n in enumerate(names) if n.startswith(f"{a}/tool/{t}/")])
                           for a in arms for t in {n.split("/")[2] for n in names if n.startswith(f"{a}/tool/")}}
        self.contype = m.geom_contype.copy()
        self.static = np.array([o == "table" or o.split("/")[0] in ("tray", "pedestal", "rack") for o in self.owners])
        self.base = self._allowed(geometry)
        self.mates = geometry.mates
        self._tools: dict[str, str] = {}
        self._posed: dict[str, Array] = {}
        self._quat = np.zeros(4)
        self._masks: dict[tuple[str, ...], np.ndarray] = {}
        self._moving: np.ndarray | str | None = "unset"
        self.enabled = np.ones(m.ngeom, dtype=bool)
        self.tolerance = TOLERANCE  # a planner sets less, to keep clear of what the verifier counts

    def _allowed(self, geometry: Geometry) -> np.ndarray:
        n = len(self.owners)
        ok = np.zeros((n, n), dtype=bool)
        static = self.static
        ok[np.ix_(static, static)] = True
        for a in self.arms:
            links = [f"arm/{a}/link{k}" for k in range(7)] + [f"tool/{a}/{t}" for (b, t) in self.tool_geoms if b == a]
            rank = {name: min(int(name[-1]) if "link" in name else 7, 7) for name in links}
            for x in links:
                for y in links:
                    if abs(rank[x] - rank[y]) <= 2:
                        self._pair(ok, x, y)
            for link in (f"arm/{a}/link0", f"arm/{a}/link1"):
                self._pair(ok, link, "table")
        parts = [f"part/{s.id}" for s in geometry.slots]
        for p in parts:
            for o in set(self.owners):
                if o.startswith("tray/") or o.startswith("pedestal/"):
                    self._pair(ok, p, o)
        return ok

    def _pair(self, ok: np.ndarray, x: str, y: str) -> None:
        gx, gy = self.owner_ids.get(x), self.owner_ids.get(y)
        if gx is None or gy is None:
            return
        ok[np.ix_(gx, gy)] = True
        ok[np.ix_(gy, gx)] = True

    def mask(self, owners: Iterable[str]) -> np.ndarray:
        """Return the geoms of ``owners`` (a prefix such as ``arm/left/`` names all its owners)."""
        key = tuple(owners)
        if key not in self._masks:
            self._masks[key] = self._mask(key)
        return self._masks[key]

    def _mask(self, owners: Iterable[str]) -> np.ndarray:
        out = np.zeros(len(self.owners), dtype=bool)
        for o in owners:
            if o.endswith("/"):
                out |= np.array([x.startswith(o) for x in self.owners])
            elif o in self.owner_ids:
                out |= self.owner_ids[o]
        return out

    def pose(self, state: State) -> None:
        """Pose the model at ``state`` (arms, mounted tools, parts) and compute its geoms' placement."""
        m, d = self.model, self.data
        for a, q in state.q.items():
            d.qpos[self.qadr[a]] = q
        for sid, mat in state.parts.items():
            if self._posed.get(sid) is mat:  # the same array as last time: a part that did not move
                continue
            self._posed[sid] = mat
            adr = self.padr[sid]
            d.qpos[adr:adr + 3] = mat[:3, 3]
            mujoco.mju_mat2Quat(self._quat, np.ascontiguousarray(mat[:3, :3]).ravel())
            d.qpos[adr + 3:adr + 7] = self._quat
        for a, tool in state.tools.items():
            if self._tools.get(a) == tool:
                continue
            for (b, t), geoms in self.tool_geoms.items():
                if b == a and len(geoms):
                    on = t == tool
                    self.enabled[geoms] = on
                    m.geom_rgba[geoms, 3] = 1.0 if on else 0.0
            self._tools[a] = tool
            self._moving = "unset"  # recompute the collision masks
        mujoco.mj_kinematics(m, d)

    def _filter(self, moving: np.ndarray | None) -> None:
        """Let MuJoCo test only the pairs that can count: with ``moving``, those touching a moving geom
        (contype 1 on moving geoms only, conaffinity 1 on all); never an unmounted tool's geoms."""
        if self._moving is moving:
            return
        m = self.model
        on = self.enabled.astype(np.int32)
        m.geom_contype[:] = on if moving is None else on * moving.astype(np.int32)
        m.geom_conaffinity[:] = on
        self._moving = moving

    def collisions(self, state: State, moving: np.ndarray | None = None,
                   allowed: Sequence[tuple[np.ndarray, np.ndarray]] = (), placed: Iterable[str] = (),
                   tol: float | None = None, ignore: np.ndarray | None = None) -> list[Contact]:
        """Return the forbidden contacts at ``state`` deeper than ``tol`` (default: ``self.tolerance``).

        ``moving`` limits them to contacts touching those geoms (a planner checks only its own arm);
        ``allowed`` adds pairs of geom groups that may touch here; ``placed`` names the slots in their
        place, whose geometry mates may touch each other; contacts touching ``ignore`` do not count.
        """
        tol = self.tolerance if tol is None else tol
        self.pose(state)
        m, d = self.model, self.data
        self._filter(moving)
        mujoco.mj_collision(m, d)
        n = d.ncon
        if n == 0:
            return []
        contact = d.contact
        dist = contact.dist
        if float(dist.min()) >= -tol:
            return []
        geom = contact.geom
        g1, g2 = geom[:, 0], geom[:, 1]
        bad = (dist < -tol) & ~self.base[g1, g2]
        if moving is not None:
            bad &= moving[g1] | moving[g2]
        if ignore is not None:
            bad &= ~(ignore[g1] | ignore[g2])
        for ga, gb in allowed:
            bad &= ~((ga[g1] & gb[g2]) | (ga[g2] & gb[g1]))
        out: list[Contact] = []
        done = set(placed)
        for k in np.flatnonzero(bad):
            a, b = self.owners[g1[k]], self.owners[g2[k]]
            if a.startswith("part/") and b.startswith("part/") and a[5:] in done and b[5:] in done \
                    and frozenset((a[5:], b[5:])) in self.mates:
                continue
            out.append(Contact(a, b, float(-dist[k])))
        return out
