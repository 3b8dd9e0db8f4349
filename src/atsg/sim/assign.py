"""ATSG instances -> geometry slots, consistently with the joins.

Units are taken in the ATSG's order. A unit joins the assembly rooted at ``part_root`` onto the one rooted
at ``main_root``: the main's root gets a free slot of its type that roots an assembly (one other slots name
as ``parent``), and the part's root a free slot of its type whose ``parent`` is the main's slot (a screw
joined onto the seat takes a screw slot of the seat), else, when the geometry's joins differ from the
ATSG's, any free slot of its type (counted in ``mismatched``). Every part instance the ATSG's product holds
gets a slot; a geometry missing a type or with too few slots of one is refused, naming it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..model import Atsg
from .geometry import Geometry, GeometryError
from .robot import Array


@dataclass(frozen=True, slots=True)
class Assignment:
    slots: Mapping[int, str]  # ATSG instance -> slot id
    mismatched: tuple[int, ...]  # instances whose slot's parent is not their join's main

    def instance(self, slot: str) -> int:
        return next(i for i, s in self.slots.items() if s == slot)


def _instances(graph: Atsg) -> dict[str, int]:
    """Return the number of part instances per type that the units join (every part of the product)."""
    seen: dict[int, str] = {}
    for u in graph.units:
        seen[u.main_root] = u.main
        seen[u.part_root] = u.part
    out: dict[str, int] = {}
    for kind in seen.values():
        out[kind] = out.get(kind, 0) + 1
    return out


def check_counts(graph: Atsg, geometry: Geometry) -> None:
    """Raise :class:`GeometryError` when a type of the ATSG's catalog has no shape or too few slots."""
    have: dict[str, int] = {}
    for s in geometry.slots:
        have[s.type] = have.get(s.type, 0) + 1
    for kind, count in sorted(_instances(graph).items()):
        if kind not in geometry.parts:
            raise GeometryError(f"parts: no shape for type {kind!r} of the catalog")
        if have.get(kind, 0) < count:
            raise GeometryError(f"slots: {have.get(kind, 0)} slots of type {kind!r}, the product has {count}")


def assign(graph: Atsg, geometry: Geometry) -> Assignment:
    """Return the slot of every part instance of ``graph``'s product (see the module's docstring)."""
    check_counts(graph, geometry)
    parents = {s.parent for s in geometry.slots}
    free = list(geometry.slots)
    out: dict[int, str] = {}
    mismatched: list[int] = []

    def take(instance: int, kind: str, parent: str | None, root: bool) -> None:
        if instance in out:
            return
        pick = next((s for s in free if s.type == kind and (s.id in parents) == root and
                     (parent is None or s.parent == parent)), None)
        if pick is None:
            pick = next((s for s in free if s.type == kind), None)
            if pick is None:
                raise GeometryError(f"slots: no free slot of type {kind!r} left for instance {instance}")
            if parent is not None:
                mismatched.append(instance)
        free.remove(pick)
        out[instance] = pick.id

    for u in graph.units:
        take(u.main_root, u.main, None, True)
        take(u.part_root, u.part, out[u.main_root], False)
    return Assignment(out, tuple(mismatched))


def by_arm(assignment: Assignment, geometry: Geometry, worker: Mapping[int, Array], targets: Mapping[str, Array],
           order: Sequence[int], batch: Mapping[int, int],
           reach: Callable[[int, str], bool] = lambda inst, sid: True) -> Assignment:
    """Return ``assignment`` with interchangeable slots (one type, one parent, neither roots an assembly, and
    joined in one image: ``batch`` gives each instance's) dealt again: taking the instances in ``order`` (of
    their picks), each gets the free slot of its group nearest the base of the arm that picks it (``worker``:
    the arm base's position) among those that arm reaches (``reach(instance, slot)``; a screw's axis may
    point where one arm cannot drive it), else among all. The joins stay as they were; the arms stop
    reaching across each other for identical parts. Slots stay with their image: the bolts of a rack's
    bottom shelf are not put in the holes of its top shelf, which is placed later."""
    parents = {s.parent for s in geometry.slots}
    group = {s.id: (s.type, s.parent) for s in geometry.slots if s.id not in parents}
    free: dict[tuple[str, str | None, int], list[str]] = {}
    for inst in order:
        sid = assignment.slots[inst]
        if sid in group:
            free.setdefault((*group[sid], batch.get(inst, 0)), []).append(sid)
    out = dict(assignment.slots)
    for inst in order:
        sid = assignment.slots[inst]
        if sid not in group or inst not in worker:
            continue
        pool = free[(*group[sid], batch.get(inst, 0))]
        best = min(pool, key=lambda x: (not reach(inst, x),
                                        float(np.linalg.norm(targets[x][:2, 3] - worker[inst][:2]))))
        pool.remove(best)
        out[inst] = best
    return Assignment(out, assignment.mismatched)
