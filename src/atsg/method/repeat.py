"""Pass 1 for a repeated step: an image marked ``"repeat": N`` ("2x") is done N times (spec, "Repeated
steps", cases a, b, c).

The image is read once, as any other (steps 1-5); this module then makes copies 2..N of the units that
reading gave, right after them and in copy order, each from new part instances of the same types and
scores (origin ``repeated``). Which units are copied, and onto what, depends on the image's present
assemblies P:

* (a) P is empty and the image built its own chain from new parts: the whole chain is built again, so N
  live assemblies of that main type result;
* (b) P is one assembly of main type M and at least N live assemblies of type M exist (an earlier
  repeated step made them): the image's units are done again on each of the N - 1 most recently changed
  other M assemblies, in recency order;
* (c) otherwise (or when a fastener-only image fastened the assembly just built, which is no new chain):
  the units that join the image's new parts are done again on the same main chain ("the other side").

Copies are appended, never regrouped (step 5 does not move a copy), and pass 2 treats them like any
other unit of the image.
"""

from __future__ import annotations

from ..model import Instance, UnitOrigin, new_instance
from .expand import make_unit
from .presence import Seen
from .state import Assembly, Join, Live, Units


def others_of(live: Live, seen: Seen, n: int) -> list[Assembly] | None:
    """Return the N - 1 live assemblies that case (b) does the image again on, most recent first, or
    ``None`` when the case does not apply. Asked after steps 1-3 and before the expansion, which may
    join the present assembly into another."""
    if len(seen.present) != 1:
        return None
    present = seen.present[0][0]
    new = {a.root for a, _ in seen.new}  # live since steps 1-3, but the image's own: not another copy's
    same = [a for a in live.most_recent_first(live.by_main, present.type) if a is not present and a.root not in new]
    return same[:n - 1] if len(same) >= n - 1 else None


def repeat(live: Live, units: Units, instances: list[Instance], image: int, n: int, seen: Seen,
           made: list[Join], others: list[Assembly] | None) -> None:
    """Append copies 2..``n`` of ``made`` (the units pass 1 gave ``image``, in the order they were made).

    ``others`` is what :func:`others_of` returned before the expansion. New instances are appended to
    ``instances``.
    """
    if not made:
        return  # nothing was built: a lone part waits, and waiting twice is waiting
    new_roots = {a.root for a, _ in seen.new}
    own_chain = made[0].main_root in new_roots
    if not seen.present and own_chain:
        case, todo = "a", made
    elif others is not None:
        case, todo = "b", made
    else:
        case, todo = "c", [j for j in made if j.part_root in new_roots]
    present = seen.present[0][0].root if seen.present else -1
    for k in range(2, n + 1):
        fresh: dict[int, Assembly] = {}  # original root -> its copy's assembly

        def stand_in(root: int, k: int = k, fresh: dict[int, Assembly] = fresh) -> Assembly:
            """The assembly that stands in copy ``k`` for the input rooted at ``root``: a new instance for a
            new part (made on first use), the next other M assembly for the present one (case b), else the
            live assembly itself (the main chain, case c)."""
            asm = fresh.get(root)
            if asm is not None:
                return asm
            src = instances[root]
            if root in new_roots:
                inst = new_instance(len(instances), src.type, image, src.position, src.score, UnitOrigin.REPEATED)
                instances.append(inst)
                asm = live.add(inst)
            elif root == present and others is not None:
                asm = others[k - 2]
            else:
                asm = live.by_main[src.type][root]
            fresh[root] = asm
            return asm

        for j in todo:
            main = live.by_main[j.main][j.main_root] if case == "c" else stand_in(j.main_root)
            part = stand_in(j.part_root)
            units.append(make_unit(live, units, image, main, part, UnitOrigin.REPEATED,
                              f"copy {k} of {n} of image {image} (\"{n}x\", case {case}): {part.type} joined "
                              f"onto {main.type} again"))
