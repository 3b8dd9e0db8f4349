"""Callouts: a step's "Nx" labels with the article numbers of what they label.

A count label outside the inventory labels the zoom circle or frame next to it: the container whose
outline its centre lies nearest to (at most :data:`NEAR_MM` outside it, or inside it); the articles
printed inside that container (or just outside it, by a zoom circle's rim, as near as a count labels it,
when no outline holds them) are what it counts. One count with several articles in one circle (a
screw and the bracket it fixes, both "2x") is one callout per article; several counts in one
container take the articles nearest to them. Articles in a container with no count (a do/don't inset)
are no callout. A count whose container was not found (a circle broken by the part drawn across it)
takes the nearest article within :data:`LOOSE_MM` that no frame holds; failing that, it is a callout of
an unknown article.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .containers import FRAME, Container
from .model import Callout, Step
from .words import ARTICLE, COUNT, Word

NEAR_MM = 12.0
LOOSE_MM = 40.0  # about a zoom circle's diameter
HOLD = 1.15  # an article printed on a circle's rim (its number runs past it) is held by it
BESIDE_MM = NEAR_MM  # an article no outline holds, this near to one (outside it), belongs to it, as a count
NOTE_WIDTH = 0.6  # a frame at least this share of the page wide is a note panel: its counts are no callouts


def _inside(region: tuple[int, int, int, int], point: tuple[float, float]) -> bool:
    return region[0] <= point[0] < region[2] and region[1] <= point[1] < region[3]


def _distance(a: Word, b: Word) -> float:
    (ax, ay), (bx, by) = a.centre, b.centre
    return float(np.hypot(ax - bx, ay - by))


def step_callouts(step: Step, words: Sequence[Word], containers: Sequence[Container], dpi: float,
                  width: int) -> list[Callout]:
    """Return the callouts of ``step`` from its page's words and containers (``width``: the page's)."""
    mine = [w for w in words if _inside(step.region, w.centre)]
    notes = [k for k in containers if k.kind == FRAME and k.box[2] - k.box[0] >= NOTE_WIDTH * width]
    counts = [w for w in mine if w.kind == COUNT and not any(k.holds(w.centre) for k in notes)]
    articles = [w for w in mine if w.kind == ARTICLE]
    near = NEAR_MM * dpi / 25.4
    inner = [k for k in containers if _inside(step.region, k.centre)]
    # An article no outline holds, printed just outside one (by a zoom circle's rim), is that one's.
    beside: dict[int, Container] = {}
    for a in articles:
        if not any(k.holds(a.centre, HOLD) for k in containers):
            gaps = sorted((k.gap(a.box), id(k), k) for k in inner)
            if gaps and gaps[0][0] <= BESIDE_MM * dpi / 25.4:
                beside[id(a)] = gaps[0][2]

    def holds(k: Container, a: Word) -> bool:
        return k.holds(a.centre, HOLD) or beside.get(id(a)) is k

    held: dict[int, list[Word]] = {}
    label_of: dict[int, Container | None] = {}
    for i, c in enumerate(counts):
        options = sorted((k.gap(c.box), id(k), k) for k in inner if k.gap(c.box) <= near)
        # The nearest outline that holds an article is what the count labels; an empty one is not.
        label = next((k for _, _, k in options if any(holds(k, a) for a in articles)), None)
        label_of[i] = label
        if label is not None:
            held[i] = [a for a in articles if holds(label, a)]
        else:
            loose = [a for a in articles if _distance(a, c) <= LOOSE_MM * dpi / 25.4
                     and not any(k.kind == FRAME and holds(k, a) for k in containers)]
            held[i] = [min(loose, key=lambda a: _distance(a, c))] if loose else []
    out: list[Callout] = []
    for i, c in enumerate(counts):
        k = label_of[i]
        inside = held.get(i, [])
        sharing = [j for j, other in label_of.items() if other is k and k is not None]
        if not inside:
            out.append(Callout(step.number, step.page, c.number, None, c.box, k))
        elif len(sharing) <= 1:
            out.extend(Callout(step.number, step.page, c.number, a.value, c.box, k) for a in inside)
        else:
            a = min(inside, key=lambda a: _distance(a, c))
            out.append(Callout(step.number, step.page, c.number, a.value, c.box, k))
    return out
