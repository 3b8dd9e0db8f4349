"""Hypothesis strategy for true manuals with repeated steps ("2x"), for tests/test_properties.py.

A product built the way flat-pack manuals with "Nx" steps build it: a sub-assembly (main S with body parts
and screws) built N times by one image marked N (case a), then optionally a step drawn on one of the N
sub-assemblies and marked N (case b), then the product's main R taking all N sub-assemblies, then
optionally a step on R marked M ("the other side", case c). Optional faults: a part missed in the case-a
drawing (each copy misses it, and pass 2 adds them back) and a weak false screw there (each copy has it,
and pass 2 removes them). The catalog counts what the true product holds.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from hypothesis import strategies as st

from atsg.catalog import Catalog, parse_catalog
from atsg.model import Detection, Image, Manual


@dataclass(frozen=True, slots=True)
class RepeatedManual:
    catalog: Catalog
    manual: Manual
    faults: int  # planted faults (0: the build must correct nothing)


_SUB_PARTS = ("leg", "rail", "block")  # ranks 4, 3, 2: below S (5), above B (1)


@st.composite
def repeated_manuals(draw: st.DrawFn) -> RepeatedManual:
    n = draw(st.integers(2, 3))
    parts: Counter[str] = Counter()
    images: list[Image] = []
    faults = 0

    # Case a: S and its parts, drawn once, built n times.
    subs = draw(st.lists(st.sampled_from(_SUB_PARTS), min_size=1, max_size=4))
    screws = draw(st.integers(0, 3))
    dets = ["frame", *subs] + ["screw"] * screws
    parts.update({t: k * n for t, k in Counter(dets).items()})
    drawn = [Detection(t) for t in dets]
    if len(subs) > 1 and draw(st.booleans()):  # a sub part the drawing misses
        del drawn[1 + draw(st.integers(0, len(subs) - 1))]
        faults += 1
    missed = len(drawn) < len(dets)
    if screws and draw(st.booleans()):  # a weak false screw
        drawn.insert(draw(st.integers(1, len(drawn))), Detection("screw", 0.2))
        faults += 1
    images.append(Image("a", tuple(drawn), repeat=n))

    # Case b: one of the n frames drawn, with new parts, done on each.
    if draw(st.booleans()):
        b = draw(st.integers(1, 2))
        b_screws = draw(st.integers(0, 2))
        # some parts it holds, drawn (step 2 matches them; after a miss it may hold fewer than drawn)
        held = [] if missed else [t for t in subs if draw(st.booleans())]
        images.append(Image("b", tuple(Detection(t) for t in ["frame", *held, *["brace"] * b, *["screw"] * b_screws]),
                            repeat=n))
        parts.update({"brace": n * b, "screw": n * b_screws})

    # The product's main takes every frame.
    top_screws = draw(st.integers(0, 4))
    images.append(Image("join", tuple(Detection(t) for t in ["top", *["frame"] * n, *["screw"] * top_screws])))
    parts.update({"top": 1, "screw": top_screws})

    # Case c: the other side, on the one top.
    if draw(st.booleans()):
        m = draw(st.integers(2, 3))
        c, c_screws = draw(st.integers(1, 2)), draw(st.integers(0, 2))
        images.append(Image("c", tuple(Detection(t) for t in ["top", *["shelf"] * c, *["screw"] * c_screws]),
                            repeat=m))
        parts.update({"shelf": m * c, "screw": m * c_screws})

    rank = {"top": 9, "shelf": 6, "frame": 5, "leg": 4, "rail": 3, "block": 2, "brace": 1, "screw": 1}
    catalog = parse_catalog({
        "product": "repeated",
        "parts": {t: {"role": "fastener" if t == "screw" else "body", "rank": rank[t], "count": k,
                      "hand": "driver" if t == "screw" else "gripper"} for t, k in parts.items() if k > 0},
        "actions": [{"main": "*", "part": "*", "motion": "place"}, {"main": "*", "part": "screw", "motion": "screw"}]
        if parts["screw"] else [{"main": "*", "part": "*", "motion": "place"}],
    })
    return RepeatedManual(catalog, Manual(tuple(images)), faults)
