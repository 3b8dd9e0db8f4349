"""Pass 1, steps 1-3 for one image: present assemblies, incorporated parts, new parts."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..model import Detection, DetectionRecord, Fate, Instance, new_instance, new_record
from .state import Assembly, Live, TypeFacts


@dataclass(slots=True)
class Seen:
    """One image's inputs: each assembly with its position (first matched detection) in the image."""

    present: list[tuple[Assembly, int]] = field(default_factory=list)
    main_position: dict[int, int] = field(default_factory=dict)  # root -> its step-1 detection
    new: list[tuple[Assembly, int]] = field(default_factory=list)
    incorporated: list[tuple[int, str]] = field(default_factory=list)
    records: list[DetectionRecord] = field(default_factory=list)


def _by_type(dets: tuple[Detection, ...], positions: list[int]) -> dict[str, list[int]]:
    groups: dict[str, list[int]] = {}
    for p in positions:
        groups.setdefault(dets[p].label, []).append(p)
    return groups


def see(live: Live, facts: TypeFacts, image: int, dets: tuple[Detection, ...], instances: list[Instance]) -> Seen:
    """Match the detections of ``image`` against the live assemblies and return what is in the image.

    New parts are appended to ``instances`` and become live (lone) assemblies.
    """
    seen = Seen()
    fate: dict[int, tuple[Fate, int]] = {}
    present: dict[int, tuple[Assembly, int]] = {}

    # Step 1: a detection of a live assembly's main type is that assembly, most recently changed first.
    for type_, positions in _by_type(dets, list(range(len(dets)))).items():
        for pos, asm in zip(positions, live.most_recent_first(live.by_main, type_), strict=False):
            fate[pos] = (Fate.PRESENT, asm.root)
            present[asm.root] = (asm, pos)
            seen.main_position[asm.root] = pos
            live.seen(asm)

    # Step 2: a body detection of a part that a live assembly already holds is that part, up to the
    # number it holds; an assembly matched only here is present too.
    fasteners = facts.fasteners
    rest = [p for p in range(len(dets)) if p not in fate and dets[p].label not in fasteners]
    for type_, positions in _by_type(dets, rest).items():
        holders = live.most_recent_first(live.holders, type_)
        k, used = 0, 0
        for pos in positions:
            while k < len(holders) and used >= holders[k].holdings[type_]:
                k, used = k + 1, 0
            if k == len(holders):
                break
            asm = holders[k]
            used += 1
            fate[pos] = (Fate.INCORPORATED, asm.root)
            seen.incorporated.append((asm.root, type_))
            if asm.root not in present or pos < present[asm.root][1]:
                present[asm.root] = (asm, pos)

    seen.present = sorted(present.values(), key=lambda ap: ap[1])

    # Step 3: everything else is a new part instance. (Once per detection: the methods are bound first.)
    add_record, add_instance, add_new, new = seen.records.append, instances.append, seen.new.append, Fate.NEW
    for pos, det in enumerate(dets):
        found = fate.get(pos)
        if found is None:
            inst = new_instance(len(instances), det.label, image, pos, det.score)
            add_instance(inst)
            add_new((live.add(inst), pos))
            add_record(new_record(pos, det.label, det.score, det.box, new, inst.id))
        else:
            add_record(new_record(pos, det.label, det.score, det.box, *found))
    return seen
