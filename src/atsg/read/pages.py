"""Each page's kind: cover, info (tools, warnings, contact), inventory, steps, end.

Pages holding a printed step are step pages. Before the first of them, a page with a count label is
the inventory (the inventory may span
pages, and share one with the tools and info pictograms); the first page, with no count, is the cover; the
rest are info (we do not tell the tools pictograms from the other info pictograms). Pages after the last
step are the end.
"""

from __future__ import annotations

from collections.abc import Sequence

from .model import COVER, END, INFO, INVENTORY, STEPS, PageKind, PageText, Step
from .words import ARTICLE, COUNT


def page_kinds(pages: Sequence[PageText], steps: Sequence[Step]) -> list[PageKind]:
    """Return the kind of every page, with the reason."""
    with_steps = {s.page for s in steps}
    first = min(with_steps, default=None)
    last = max(with_steps, default=None)
    out = []
    for p in pages:
        counts = sum(w.kind == COUNT for w in p.words)
        labels = sum(w.kind in (COUNT, ARTICLE) for w in p.words)
        if p.number in with_steps:
            numbers = sorted(s.number for s in steps if s.page == p.number)
            out.append(PageKind(p.number, STEPS, f"printed step(s) {', '.join(map(str, numbers))}"))
        elif (first is None or p.number < first) and counts:
            out.append(PageKind(p.number, INVENTORY, f"{counts} count and {labels - counts} article labels "
                                "before the first step"))
        elif last is not None and p.number > last:
            out.append(PageKind(p.number, END, "after the last printed step"))
        elif p.number == 1:
            out.append(PageKind(p.number, COVER, "the first page, with no step and no inventory"))
        else:
            out.append(PageKind(p.number, INFO, "before the steps, no inventory counts"))
    return out
