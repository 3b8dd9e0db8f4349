"""The paper's Table II (nodes per image) and Table III (complemented parts), on the final units.

Per image, the node figures count the nodes that touch that image's units, so a node shared by two
images (the assembly carried from one to the next, a holding hand) counts in both; the entire ATSG
counts distinct nodes. The part-information and count columns of the entire ATSG are sums.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from operator import attrgetter
from typing import TypeVar

from ..frozen import fast_constructor
from ..model import (
    Correction,
    CorrectionKind,
    ImageRecord,
    ImageStats,
    Node,
    NodeKind,
    Stats,
    Totals,
    Unit,
    counts,
)
from .rebuild import absorb
from .state import ImageTrace

_K = TypeVar("_K")
_NONE: dict[str, int] = {}  # no correction of a kind in an image (never written to)
new_image_stats, new_totals = fast_constructor(ImageStats), fast_constructor(Totals)  # a row per image


def _tally(items: Iterable[_K], into: dict[_K, int] | None = None) -> dict[_K, int]:
    """Count ``items`` into a plain dict: an image has a handful, and a Counter's Python-level __init__
    and __missing__ cost more than counting them, three times per image."""
    out: dict[_K, int] = {} if into is None else into
    for x in items:
        out[x] = out.get(x, 0) + 1
    return out


def _part_info(trace: ImageTrace, held: dict[int, dict[str, int]], took_part: set[int],
               types: dict[int, str]) -> tuple[dict[str, int], dict[str, int]]:
    standing = _tally(trace.regrouped, _tally(trace.incorporated))
    added: dict[str, int] = {}
    for root, _ in trace.present:
        # Every type an assembly holds is visited on each image it is present in, so this loop runs over
        # the whole of a growing assembly: plain dicts and .get, no Python call per type, and a type
        # with nothing added gets no entry (counts() ignores 0).
        for t, n in held.get(root, {}).items():
            extra = n - standing.get((root, t), 0)
            if extra > 0:
                added[t] = added.get(t, 0) + extra
    removed = _tally(t for _, t in trace.incorporated) if trace.incorporated else {}
    for root, main_pos in trace.present:
        if main_pos >= 0 and root not in took_part:
            removed[types[root]] = removed.get(types[root], 0) + 1
    return added, removed


def tabulate(units: tuple[Unit, ...], nodes: tuple[Node, ...], traces: tuple[ImageTrace, ...],
             records: tuple[ImageRecord, ...], corrections: tuple[Correction, ...],
             types: dict[int, str]) -> Stats:
    """Return the per-image rows and the entire-ATSG row of Tables II and III.

    ``types`` maps each present assembly's root instance to its type.
    """
    by_image: dict[int, list[Unit]] = {}
    for u in units:
        by_image.setdefault(u.image, []).append(u)
    fixes: dict[tuple[int, CorrectionKind], Counter[str]] = {}
    for c in corrections:
        fixes.setdefault((c.image, c.kind), Counter())[c.type] += 1

    held: dict[int, dict[str, int]] = {}  # root -> subordinate parts after the units applied so far
    rows: list[ImageStats] = []
    for trace, record in zip(traces, records, strict=True):
        i = trace.image
        mine = by_image.get(i, [])
        # One pass over the image's units fills all three sets; set comprehensions over a tuple per
        # unit built and dropped a tuple for each of the 100,000 units, three times over.
        took_part: set[int] = set()
        objects: set[str] = set()
        hands: set[str] = set()
        for u in mine:
            took_part.add(u.main_root)
            took_part.add(u.part_root)
            objects.add(u.main_input)
            objects.add(u.part_input)
            objects.add(u.output)
            hands.add(u.hand_node)
            hands.add(u.holding_node)
        added, removed = _part_info(trace, held, took_part, types)
        for u in mine:
            absorb(held, u.main_root, u.part_root, u.part)
        c_add = fixes.get((i, CorrectionKind.ADDED), _NONE)
        c_rem = fixes.get((i, CorrectionKind.REMOVED), _NONE)
        rows.append(new_image_stats(
            i, record.name,
            new_totals(len(objects), len(mine), len(hands), sum(added.values()), sum(removed.values()),
                       sum(c_add.values()), sum(c_rem.values())),
            counts(added) if added else (), counts(removed) if removed else (), counts(c_add) if c_add else (),
            counts(c_rem) if c_rem else ()))

    kinds = Counter(map(attrgetter("kind"), nodes))  # C-level over 400,000 nodes
    entire = Totals(
        kinds[NodeKind.OBJECT], kinds[NodeKind.MOTION], kinds[NodeKind.HAND],
        sum(r.totals.part_info_added for r in rows), sum(r.totals.part_info_removed for r in rows),
        sum(r.totals.count_added for r in rows), sum(r.totals.count_removed for r in rows))
    return Stats(tuple(rows), entire)
