"""Pass 1, steps 4-5 for one image: expand its inputs into two-input units, regroup late-drawn parts."""

from __future__ import annotations

from ..model import UnitOrigin
from .presence import Seen
from .state import Assembly, Join, Live, TypeFacts, Units, new_join


def make_unit(live: Live, units: Units, image: int, main: Assembly, part: Assembly, origin: UnitOrigin,
          note: str) -> Join:
    """Return the unit in which ``main`` takes ``part`` (numbered next), and join them in ``live``."""
    units.seq += 1  # the new unit's number (see Units.seq)
    join = new_join(units.seq, image, main.root, part.root, main.type, part.type, origin, note)
    live.join(main, part)
    return join


def expand(live: Live, units: Units, facts: TypeFacts, image: int, seen: Seen) -> list[tuple[int, str]]:
    """Add the units of ``image`` to ``units``; return the (root, type) of every part regrouped out."""
    fastener, rank = facts.fasteners, facts.rank
    new_body = [(a, p) for a, p in seen.new if a.type not in fastener]
    new_fasteners = [(a, p) for a, p in seen.new if a.type in fastener]

    if new_fasteners and not seen.present and not new_body:
        # A fastener-only image shows the fastening of what was just built.
        target = live.last_changed
        if target is not None:
            for asm, pos in new_fasteners:
                units.append(make_unit(live, units, image, target, asm, UnitOrigin.DETECTED,
                                   f"{asm.type} (image {image}, detection {pos + 1}) fastens the "
                                   f"{target.type} assembly that was just built"))
        return []

    inputs = seen.present + seen.new
    if len(inputs) < 2:
        return []

    def precedence(item: tuple[Assembly, int]) -> tuple[bool, int, int, int]:
        asm, pos = item
        is_body, type_rank = facts.precedence[asm.type]
        return (is_body, type_rank, asm.size, -pos)

    main, _ = max(inputs, key=precedence)
    others = [it for it in inputs if it[0] is not main]
    body = sorted((it for it in others if it[0].type not in fastener), key=lambda it: (-rank[it[0].type], it[1]))
    fasteners = sorted((it for it in others if it[0].type in fastener), key=lambda it: it[1])

    # Step 5: a new body part of a type already joined onto this assembly, in an image that also joins
    # a type never joined onto it, was drawn late: it belongs after the earlier units of its type.
    regroup: dict[int, Join] = {}  # root of the part -> unit to insert after
    if facts.regroup and main.has_units:
        before = main.joined_types
        if any(a.type not in before for a, _ in body):
            new_roots = {a.root for a, _ in new_body}
            for asm, _ in body:
                anchor = units.last_of.get((main.root, asm.type))
                if asm.root in new_roots and asm.type in before and anchor is not None:
                    regroup[asm.root] = anchor

    moved: list[tuple[int, str]] = []
    anchors: dict[str, Join] = {}
    for asm, pos in body + fasteners:
        where = regroup.get(asm.root)
        if where is None:
            units.append(make_unit(live, units, image, main, asm, UnitOrigin.DETECTED,
                               f"{asm.type} (image {image}, detection {pos + 1}) joined onto {main.type}"))
            continue
        anchor = anchors.get(asm.type, where)
        join = make_unit(live, units, anchor.image, main, asm, UnitOrigin.REGROUPED,
                     f"{asm.type} detected as new in image {image} (detection {pos + 1}) beside a first "
                     f"joining of another type: drawn late, so moved after the last {asm.type} unit on "
                     f"{main.type} (image {anchor.image})")
        units.insert_after(anchor, join)
        anchors[asm.type] = join
        moved.append((main.root, asm.type))
    return moved
