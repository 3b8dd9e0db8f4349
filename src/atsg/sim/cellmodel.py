"""Everything the simulation derives before it moves: slots, stations, trays, targets and the MJCF text.

:func:`prepare` checks that the geometry fits the ATSG (every type shaped, enough slots), assigns the
instances to slots, gives each assembly a station (turned about the vertical where the arms would not
reach a slot of it otherwise, :mod:`.orient`) and each waiting part a tray place, and checks that
the finished product is consistent: no two parts collide in their own slots unless the geometry lists
them as mates (else :class:`GeometryError`, exit 2).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..model import Atsg
from ..plan.cell import Cell
from ..plan.timeline import Kind, Plan
from .assign import Assignment, assign, by_arm, interchangeable
from .geometry import Geometry, GeometryError
from .mjcf import build_mjcf
from .orient import choose_turns, reacher, reaches, turned
from .robot import Array
from .scene import DRIVERS, Layout, Scene, layout, resting, station_poses, target_poses
from .world import State, World


@dataclass(frozen=True, slots=True)
class Prepared:
    cell: Cell
    scene: Scene
    geometry: Geometry
    assignment: Assignment
    layout: Layout
    targets: Mapping[str, Array]  # slot -> world pose once joined (in its parent's station)
    finals: Mapping[str, Array]  # slot -> world pose in the finished product (at the product root's station)
    xml: str
    driven: frozenset[str] = frozenset()  # the part types a driver or wrench turns: held along their axis

    @property
    def starts(self) -> dict[str, Array]:
        return {**self.layout.starts, **self.layout.stations}


def finished_poses(geometry: Geometry, stations: Mapping[str, Array]) -> dict[str, Array]:
    """Return each slot's world pose in the finished product, which stands at its root's station."""
    root = next(s for s in geometry.slots if s.parent is None)
    at = stations[root.id] @ np.linalg.inv(root.matrix)
    return {s.id: at @ s.matrix for s in geometry.slots}


def _height(geometry: Geometry, sid: str, rot: Array) -> float:
    """Return how tall slot ``sid``'s part stands in orientation ``rot``."""
    lo, hi = geometry.extent(geometry.slot(sid).type)
    z = [float((rot @ np.array([a, b, c]))[2]) for a in (lo[0], hi[0]) for b in (lo[1], hi[1]) for c in (lo[2], hi[2])]
    return max(z) - min(z)


def _still_waiting(geometry: Geometry, assignment: Assignment, graph: Atsg, plan: Plan | None,
                   rest: Mapping[str, Array], tray: float) -> dict[str, float]:
    """Return per waiting slot how high (over the table) the parts still on the trays when it is picked
    reach: the tallest of those picked after it (in the plan's order, else the ATSG's), on its tray."""
    if plan is not None:
        order = [assignment.slots[i] for i in _pickers(plan)[1]]
    else:
        order = [assignment.slots[u.part_root] for u in graph.units]
    out, tallest = {}, 0.0
    for sid in reversed([s for s in order if s in rest]):
        out[sid] = tray + tallest if tallest > 0 else 0.0
        tallest = max(tallest, _height(geometry, sid, rest[sid]))
    return out


def _pickers(plan: Plan) -> tuple[dict[int, str], list[int]]:
    """Return the arm that picks each part instance, and the instances in pick order."""
    picks = sorted((p.start, lane.arm, p.part_instance) for lane in plan.lanes for p in lane.primitives
                   if p.kind is Kind.PICK and p.part_instance is not None)
    return {i: arm for _, arm, i in picks}, [i for _, _, i in picks]


def prepare(graph: Atsg, cell: Cell, scene: Scene, geometry: Geometry, plan: Plan | None = None) -> Prepared:
    """Return what :mod:`atsg.sim.execute` needs; raise :class:`GeometryError` or ``CellError`` (exit 2).

    With ``plan``, identical parts go to the slots nearest the arm that picks them (:func:`assign.by_arm`).
    """
    assignment = assign(graph, geometry)
    used = set(assignment.slots.values())
    geometry = Geometry(geometry.product, geometry.scale, geometry.parts,
                        tuple(s for s in geometry.slots if s.id in used), geometry.mates)
    driven = frozenset(u.part for u in graph.units if u.hand in DRIVERS)
    unturned = station_poses(geometry, scene)
    waiting = [s.id for s in geometry.slots if s.id not in unturned]
    # the trays do not turn with the assemblies: each part waits as it would at no turn
    rest = resting(geometry, unturned, waiting, driven)
    over = _still_waiting(geometry, assignment, graph, plan, rest, scene.tray_height)
    index = {a.name: k for k, a in enumerate(scene.arms)}
    batch = {u.part_root: u.image for u in graph.units}
    demand: list[tuple[list[int], list[str]]] = []
    if plan is not None:
        picker, order = _pickers(plan)
        demand = [([index[picker[i]] for i in members], slots)
                  for members, slots in interchangeable(assignment, geometry, order, batch)]
    stations = turned(geometry, unturned, choose_turns(geometry, scene, unturned, driven, over, demand))
    targets = target_poses(geometry, stations)
    gripped = frozenset(u.part for u in graph.units if u.hand == "gripper")
    lay = layout(geometry, scene, stations, rest, waiting, gripped)
    if plan is not None:  # an instance is picked from its slot's tray: its arm must reach both
        reach = reacher(geometry, scene, stations, driven, over)
        tool = max(scene.tools.values())
        up = np.array([0.0, 0.0, 1.0])

        def picks(k: int, sid: str) -> bool:
            lo, hi = geometry.extent(geometry.slot(sid).type)
            start = lay.starts[sid]
            return reaches(scene, k, tool, start[:3, :3] @ ((lo + hi) / 2) + start[:3, 3], up, False)

        worker = {i: scene.arm(arm).base[:3, 3] for i, arm in picker.items()}
        assignment = by_arm(assignment, geometry, worker, targets, order, batch,
                            lambda inst, sid: reach(index[picker[inst]], sid) and picks(index[picker[inst]], sid))
    tools = {a.name: a.tools for a in cell.arms}
    xml = build_mjcf(scene, tools, geometry, lay)
    finals = finished_poses(geometry, stations)
    world = World(xml, geometry, cell.arm_names)
    far = {a.name: np.array(a.home) for a in scene.arms}
    state = State(far, {a.name: a.start_tool for a in cell.arms}, finals)
    hits = world.collisions(state, moving=world.mask(["part/"]), placed=used)
    hits = [c for c in hits if c.a.startswith("part/") and c.b.startswith("part/")]
    if hits:
        c = hits[0]
        raise GeometryError(f"slots: {c.a[5:]} and {c.b[5:]} collide in their own slots ({c.depth * 1000:.1f} mm "
                            "deep) and are not listed as mates: the geometry is inconsistent")
    return Prepared(cell, scene, geometry, assignment, lay, targets, finals, xml, driven)
