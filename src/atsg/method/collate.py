"""Pass 2: collate the units with the catalog's total count of each part type (spec, "Pass 2")."""

from __future__ import annotations

import heapq
from dataclasses import dataclass

from ..catalog import Catalog
from ..model import Correction, CorrectionKind, Instance, UnitOrigin
from .pass1 import Pass1
from .state import Join


@dataclass(frozen=True, slots=True)
class Collated:
    """The corrected units in execution order, all instances (count-added ones appended), the
    corrections made, the warnings, and whether a count conflict was left unresolved."""

    joins: tuple[Join, ...]
    instances: tuple[Instance, ...]
    corrections: tuple[Correction, ...]
    warnings: tuple[str, ...]
    conflict: bool


def collate(catalog: Catalog, p1: Pass1) -> Collated:
    """Drop stray lone parts, remove excess instances, add missing ones; return the corrected units."""
    insts = list(p1.instances)
    corrections: list[Correction] = []
    warnings: list[str] = []
    conflict = False

    for root in p1.lone:
        inst = insts[root]
        corrections.append(Correction(CorrectionKind.DROPPED, inst.type, inst.image, root,
                                      "a lone part that never joined anything"))
        warnings.append(f"image {inst.image}: dropped a lone {inst.type} (detection {inst.position + 1}) "
                        "that never joined anything")

    roots = {j.main_root for j in p1.joins}
    in_units: dict[str, set[int]] = {t: set() for t in catalog.names}
    for j in p1.joins:
        in_units[j.part].add(j.part_root)
    for r in roots:
        in_units[insts[r].type].add(r)

    # Excess: remove the weakest, latest non-root instances together with the unit that joined them.
    removed: set[int] = set()
    for part in catalog.parts:
        have = in_units[part.name]
        excess = len(have) - part.count
        if excess <= 0:
            continue
        candidates = [insts[x] for x in have if x not in roots]
        # The same as sorted(...)[:excess], without sorting every screw of the product to drop a few.
        for inst in heapq.nsmallest(excess, candidates, key=lambda s: (s.score, -s.image, -s.position)):
            removed.add(inst.id)
            corrections.append(Correction(
                CorrectionKind.REMOVED, part.name, inst.image, inst.id,
                f"the catalog counts {part.count} {part.name}, the units held {len(have)}: removed the "
                f"weakest, latest one (image {inst.image}, detection {inst.position + 1}, score {inst.score:g})"))
        if excess > len(candidates):
            conflict = True
            warnings.append(f"count conflict: {part.name} appears {len(have)} times but the catalog counts "
                            f"{part.count}, and {excess - len(candidates)} of them root an assembly chain; "
                            "not removing a chain root")
    joins = [j for j in p1.joins if j.part_root not in removed]
    corrections.extend(Correction(CorrectionKind.REGROUPED, j.part, j.image, j.part_root, j.note)
                       for j in joins if j.origin is UnitOrigin.REGROUPED)

    # Shortage: add units right after the last unit that joins the type, else onto the final product.
    last_of: dict[str, int] = {j.part: k for k, j in enumerate(joins)}
    add_after: dict[int, list[Join]] = {}
    at_end: list[Join] = []
    seq = max((j.seq for j in p1.joins), default=0)
    for part in catalog.parts:
        missing = part.count - len(in_units[part.name] - removed)
        if missing <= 0:
            continue
        k = last_of.get(part.name)
        if k is None and not joins:
            conflict = True
            warnings.append(f"{part.name} is missing {missing} and there is no unit to add it to")
            continue
        anchor = joins[k] if k is not None else joins[-1]
        if k is None:
            warnings.append(f"{part.name} was never seen: added {missing} onto the final product "
                            f"({anchor.main}) in image {anchor.image}")
        for _ in range(missing):
            inst = Instance(len(insts), part.name, anchor.image, -1, 1.0, UnitOrigin.COUNT_ADDED)
            insts.append(inst)
            seq += 1
            why = (f"the catalog counts {part.count} {part.name}, the units held {part.count - missing}: "
                   + (f"added after the last {part.name} unit" if k is not None else "added to the final product"))
            (add_after.setdefault(k, []) if k is not None else at_end).append(
                Join(seq, anchor.image, anchor.main_root, inst.id, anchor.main, part.name,
                     UnitOrigin.COUNT_ADDED, why))
            corrections.append(Correction(CorrectionKind.ADDED, part.name, anchor.image, inst.id, why))

    out: list[Join] = []
    for k, j in enumerate(joins):
        out.append(j)
        out.extend(add_after.get(k, ()))
    out.extend(at_end)
    return Collated(tuple(out), tuple(insts), tuple(corrections), tuple(warnings), conflict)
