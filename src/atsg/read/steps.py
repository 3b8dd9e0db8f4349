"""The printed step numbers, in sequence, and the region of each step on its page.

A step number is a bold number (:data:`~.words.NUMBER` words are bold and at least ``STEP_MM`` tall by
construction). A manual prints more such numbers than its steps (a tightening order 1-4 in a detail
panel, a "2" of a two-part inset), so the steps are the longest run of candidates that counts up by one
through the pages (within a page in any order, the pages in order); ties go to the run that starts at
the lowest number, then to the one whose numbers are most alike in size.

A page holding several steps draws them apart only by white space: steps whose numbers share a row
split it at the next number's left edge; rows split at the next row's top. A region ends above the page's
footer (the last band of ink below a blank strip, at the bottom of the page).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .glyphs import INK, Grey
from .model import PageText, Step
from .words import NUMBER, Word

FOOTER_SHARE = 0.1  # the footer lies in this bottom share of the page
FOOTER_GAP_MM = 2.0
_ROW = 1.5  # numbers whose tops lie within this many number heights share a row
_ABOVE = 0.5  # a region starts this many number heights above its number


def _chain(cands: list[tuple[int, Word]]) -> list[int]:
    """Return the indexes of the longest +1 run (pages non-decreasing) among (page, word) candidates."""
    n = len(cands)
    length = [1] * n
    back = [-1] * n
    order = sorted(range(n), key=lambda i: (cands[i][0], cands[i][1].number))
    for a_pos, i in enumerate(order):
        for j in order[:a_pos]:
            if cands[j][1].number == cands[i][1].number - 1 and cands[j][0] <= cands[i][0]:
                size_i, size_j = cands[i][1].size, cands[j][1].size
                if length[j] + 1 > length[i] or (length[j] + 1 == length[i] and back[i] >= 0
                                                 and abs(size_j - size_i) < abs(cands[back[i]][1].size - size_i)):
                    length[i] = length[j] + 1
                    back[i] = j
    if not n:
        return []
    best = max(range(n), key=lambda i: (length[i], -(cands[i][1].number - length[i])))
    run = []
    while best >= 0:
        run.append(best)
        best = back[best]
    return run[::-1]


def footer_top(grey: Grey, dpi: float) -> int:
    """Return the y where a page's footer (page number, article codes) begins; the page height if none."""
    h = grey.shape[0]
    rows = np.asarray((grey < INK).any(axis=1), dtype=bool)
    gap = max(1, round(FOOTER_GAP_MM * dpi / 25.4))
    start = int(h * (1 - FOOTER_SHARE))
    blank = 0
    last_ink = None
    for y in range(h - 1, start - 1, -1):
        if rows[y]:
            if blank >= gap and last_ink is not None:
                return y + 1 + blank // 2
            last_ink = y
            blank = 0
        else:
            blank += 1
    # The drawing ends above the footer's share: the footer starts a gap above its own top ink.
    return max(start, last_ink - gap) if last_ink is not None and blank >= gap else h


def regions(marks: Sequence[Word], size: tuple[int, int], bottom: int) -> list[tuple[int, int, int, int]]:
    """Return one region per step number on a page (``marks`` in any order; result in their order)."""
    width, _ = size
    order = sorted(range(len(marks)), key=lambda i: (marks[i].box[1], marks[i].box[0]))
    rows: list[list[int]] = []
    for i in order:
        h = marks[i].box[3] - marks[i].box[1]
        if rows and marks[i].box[1] - marks[rows[-1][0]].box[1] <= _ROW * h:
            rows[-1].append(i)
        else:
            rows.append([i])
    out: dict[int, tuple[int, int, int, int]] = {}
    for r, row in enumerate(rows):
        row.sort(key=lambda i: marks[i].box[0])
        top = 0 if r == 0 else int(min(marks[i].box[1] - _ABOVE * (marks[i].box[3] - marks[i].box[1]) for i in row))
        if r + 1 < len(rows):
            nxt = rows[r + 1]
            end = int(min(marks[i].box[1] - _ABOVE * (marks[i].box[3] - marks[i].box[1]) for i in nxt))
        else:
            end = bottom
        starts = [int(marks[i].box[0] - _ABOVE * (marks[i].box[3] - marks[i].box[1])) for i in row]
        for k, i in enumerate(row):
            left = 0 if k == 0 else starts[k]
            right = width if k + 1 == len(row) else starts[k + 1]
            out[i] = (max(0, left), max(0, top), min(width, right), max(top + 1, end))
    return [out[i] for i in range(len(marks))]


def find_steps(pages: Sequence[PageText], bottoms: Sequence[int]) -> list[Step]:
    """Return the printed steps of a manual in order, each with its region (``bottoms``: each page's
    footer top, :func:`footer_top`)."""
    cands = [(p.number, w) for p in pages for w in p.words if w.kind == NUMBER]
    run = [cands[i] for i in _chain(cands)]
    steps: list[Step] = []
    by_page: dict[int, list[Word]] = {}
    for page, w in run:
        by_page.setdefault(page, []).append(w)
    for p, bottom in zip(pages, bottoms, strict=True):
        marks = by_page.get(p.number, [])
        for w, region in zip(marks, regions(marks, p.size, bottom), strict=True):
            steps.append(Step(w.number, p.number, w.box, region))
    return sorted(steps, key=lambda s: s.number)


def page_bottoms(greys: Sequence[Grey], dpi: float) -> list[int]:
    """Return each page's footer top."""
    return [footer_top(g, dpi) for g in greys]


__all__ = ["find_steps", "footer_top", "page_bottoms", "regions"]
