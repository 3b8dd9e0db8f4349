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


def interchangeable(assignment: Assignment, geometry: Geometry, order: Sequence[int],
                    batch: Mapping[int, int]) -> list[tuple[list[int], list[str]]]:
    """Return the groups of instances (in ``order``, of their picks) and the slots they share: one type, one
    parent, neither roots an assembly, joined in one image (``batch`` gives each instance's); any other
    instance of ``order`` alone with its slot."""
    parents = {s.parent for s in geometry.slots}
    kinds = {s.id: (s.type, s.parent) for s in geometry.slots if s.id not in parents}
    groups: dict[tuple[str, str | None, int], tuple[list[int], list[str]]] = {}
    for inst in order:
        sid = assignment.slots[inst]
        key = (*kinds[sid], batch.get(inst, 0)) if sid in kinds else (sid, "", -1)
        members, slots = groups.setdefault(key, ([], []))
        members.append(inst)
        slots.append(sid)
    return list(groups.values())


def matching(wants: Sequence[int], slots: Sequence[str], ok: Callable[[int, str], bool]) -> dict[int, str]:
    """Return a largest matching of the entries of ``wants`` (by index) to ``slots`` over the pairs ``ok``
    allows (``ok(want, slot)``), each entry trying the slots in their order first (Kuhn's augmenting paths)."""
    owner: dict[str, int] = {}

    def place(i: int, seen: set[str]) -> bool:
        for sid in slots:
            if sid in seen or not ok(wants[i], sid):
                continue
            seen.add(sid)
            if sid not in owner or place(owner[sid], seen):
                owner[sid] = i
                return True
        return False

    for i in range(len(wants)):
        place(i, set())
    return {i: sid for sid, i in owner.items()}


def by_arm(assignment: Assignment, geometry: Geometry, worker: Mapping[int, Array], targets: Mapping[str, Array],
           order: Sequence[int], batch: Mapping[int, int],
           reach: Callable[[int, str], bool] = lambda inst, sid: True) -> Assignment:
    """Return ``assignment`` with interchangeable slots (:func:`interchangeable`) dealt again: as many of
    the instances as can be get a slot that the arm that picks them reaches (``reach(instance, slot)``; a
    screw's axis may point where one arm cannot drive it), each taking, in ``order`` (of their picks), the
    nearest to the base of that arm (``worker``: the base's position) that leaves the others theirs; the
    rest get the slots left, nearest first. The joins stay as they were; the arms stop reaching across
    each other for identical parts. Slots stay with their image: the bolts of a rack's bottom shelf are
    not put in the holes of its top shelf, which is placed later."""
    out = dict(assignment.slots)
    for members, slots in interchangeable(assignment, geometry, [i for i in order if i in worker], batch):
        if len(members) == 1:
            continue

        def near(inst: int, sid: str) -> float:
            return float(np.linalg.norm(targets[sid][:2, 3] - worker[inst][:2]))

        got: dict[int, str] = {}
        for k, inst in enumerate(members):  # each the nearest that keeps the largest matching of the rest
            free = [s for s in slots if s not in got.values()]
            rest = members[k + 1:]
            need = len(matching(members[k:], free, reach))
            for sid in sorted(free, key=lambda x: near(inst, x)):
                left = [s for s in free if s != sid]
                if len(matching(rest, left, reach)) + reach(inst, sid) == need:
                    got[inst] = sid
                    break
            else:
                got[inst] = min(free, key=lambda x: near(inst, x))
        out.update(got)
    return Assignment(out, assignment.mismatched)
