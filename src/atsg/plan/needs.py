"""What a cell must offer a catalog's product, known before anything is detected or built.

Every unit's motion comes from one of the catalog's action rules, and its tool is the joined part's
hand, so a cell that lacks a rule's motion or a part's hand may fail only at the plan stage, after the
whole manual was read: :func:`lacks` says so from the catalog alone, in the cell's and the catalog's words.
"""

from __future__ import annotations

from ..catalog import Catalog
from .cell import Cell


def lacks(catalog: Catalog, cell: Cell) -> tuple[str, ...]:
    """Return what ``cell`` lacks for ``catalog``: one phrase per missing motion (with the first rule
    that names it) and per tool no arm carries (with the part types whose hand it is); empty when none."""
    out: list[str] = []
    known = {m.name for m in cell.motions}
    for motion in dict.fromkeys(r.motion for r in catalog.actions):
        if motion not in known:
            rule = next(r for r in catalog.actions if r.motion == motion)
            out.append(f"motion {motion!r} (action {rule.main}/{rule.part})")
    for tool in dict.fromkeys(p.hand for p in catalog.parts):
        if not cell.carriers(tool):
            users = ", ".join(p.name for p in catalog.parts if p.hand == tool)
            out.append(f"tool {tool!r} (hand of {users})")
    return tuple(out)
