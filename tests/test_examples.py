"""The bundled colour-box and steel-rack examples: they converge, and every correction is the one designed.

Each example's README says what its manual shows and which occlusion and false detection it carries.
"""

from __future__ import annotations

import dataclasses

import pytest

import atsg
from atsg.model import Atsg, CorrectionKind
from tests.corpus import built, load

Row = tuple[int, str, str, str, str]
Fix = tuple[str, str, int]

D, R, A = "detected", "regrouped", "count-added"
ADDED, REMOVED = CorrectionKind.ADDED.value, CorrectionKind.REMOVED.value
# Regrouping is checked on the units (origin "regrouped"); these are the count check's corrections.
COUNT_KINDS = {CorrectionKind.ADDED, CorrectionKind.REMOVED, CorrectionKind.DROPPED}


def _rows(image: int, motion: str, main: str, part: str, *origins: str) -> list[Row]:
    return [(image, motion, main, part, o) for o in origins]


BOX, DRAWER = "side_panel", "drawer_front"
COLOR_BOX: list[Row] = [
    *_rows(1, "insert", BOX, "dowel", D, D, D, D),
    *_rows(2, "place", BOX, "top_board", D),
    *_rows(2, "place", BOX, "bottom_board", D),
    *_rows(2, "lock", BOX, "cam_lock", D, D),
    *_rows(3, "insert", BOX, "dowel", D, D, D, D),  # fastener-only close-up: onto the box just built
    *_rows(4, "place", BOX, "side_panel", D),
    *_rows(4, "lock", BOX, "cam_lock", D, A),  # one cam lock hidden behind the panel
    *_rows(5, "place", DRAWER, "drawer_side", D, R),  # the second side, missed here, detected in image 6
    *_rows(5, "screw", DRAWER, "screw", D, D, D, D),
    *_rows(6, "slide", DRAWER, "drawer_bottom", D),
    *_rows(6, "place", DRAWER, "drawer_back", D),
    *_rows(6, "screw", DRAWER, "screw", D, D),
    *_rows(7, "place", DRAWER, "handle", D),
    *_rows(7, "screw", DRAWER, "screw", D, D),  # the callout's third screw is removed
    *_rows(8, "place", BOX, "back_panel", D),
    *_rows(8, "nail", BOX, "nail", D, D, D, D, D, D, A, A),
    *_rows(9, "insert", BOX, "drawer_front", D),
]

RACK = "shelf"
STEEL_RACK: list[Row] = [
    *_rows(1, "insert", RACK, "post", D, D, D, D),
    *_rows(1, "screw", RACK, "bolt", D, D, D, D),
    *_rows(2, "tap", RACK, "foot", D, D, D, A),  # one foot cap hidden behind the rack
    *_rows(3, "place", RACK, "shelf", D),
    *_rows(3, "screw", RACK, "bolt", D, D, D, D),
    *_rows(4, "place", RACK, "shelf", D),  # a repeated shelf step stays in its image
    *_rows(4, "screw", RACK, "bolt", D, D, D, D),  # the callout's fifth post is removed
    *_rows(5, "place", RACK, "shelf", D),
    *_rows(5, "screw", RACK, "bolt", D, D, A, A),  # the two back bolts are hidden
]

SEQUENCES = {"color-box": COLOR_BOX, "steel-rack": STEEL_RACK}

CORRECTIONS: dict[str, list[Fix]] = {
    "color-box": [(ADDED, "cam_lock", 4), (ADDED, "nail", 8), (ADDED, "nail", 8), (REMOVED, "screw", 7)],
    "steel-rack": [(ADDED, "bolt", 5), (ADDED, "bolt", 5), (ADDED, "foot", 2), (REMOVED, "post", 4)],
}
# With --min-score 0.5 the false detection never reaches the method, and the weak nail neither.
CORRECTIONS_MIN_SCORE: dict[str, list[Fix]] = {
    "color-box": [(ADDED, "cam_lock", 4), (ADDED, "nail", 8), (ADDED, "nail", 8), (ADDED, "nail", 8)],
    "steel-rack": [(ADDED, "bolt", 5), (ADDED, "bolt", 5), (ADDED, "foot", 2)],
}

FINAL = {
    "color-box": ("side_panel", {
        "side_panel": 2, "top_board": 1, "bottom_board": 1, "back_panel": 1, "drawer_front": 1, "drawer_side": 2,
        "drawer_bottom": 1, "drawer_back": 1, "handle": 1, "dowel": 8, "cam_lock": 4, "screw": 8, "nail": 8}),
    "steel-rack": ("shelf", {"shelf": 4, "post": 4, "foot": 4, "bolt": 16}),
}

STEPS = {"color-box": 9, "steel-rack": 5}
NAMES = sorted(SEQUENCES)


def _sequence(graph: Atsg) -> list[Row]:
    return [(u.image, u.motion, u.main, u.part, u.origin.value) for u in graph.units]


def _fixes(graph: Atsg) -> list[Fix]:
    return sorted((c.kind.value, c.type, c.image) for c in graph.corrections if c.kind in COUNT_KINDS)


@pytest.mark.parametrize("name", NAMES)
def test_example_converges_with_the_designed_unit_sequence(name: str) -> None:
    graph = built(name)
    assert graph.consistent, graph.warnings
    assert graph.warnings == ()
    assert _sequence(graph) == SEQUENCES[name]


@pytest.mark.parametrize("name", NAMES)
def test_example_count_corrections(name: str) -> None:
    assert _fixes(built(name)) == CORRECTIONS[name]


@pytest.mark.parametrize("name", NAMES)
def test_example_final_product_holds_every_catalog_part_count_times(name: str) -> None:
    catalog, _ = load(name)
    final = built(name).final
    assert final is not None
    main, parts = FINAL[name]
    assert final.main == main
    assert dict(final.parts) == parts == {p.name: p.count for p in catalog.parts}


@pytest.mark.parametrize("name", NAMES)
def test_parts_list_page_is_skipped(name: str) -> None:
    _, manual = load(name)
    assert manual.images[0].kind == "parts"
    graph = built(name)
    assert [r.name for r in graph.images] == [im.name for im in manual.steps]
    assert len(graph.images) == STEPS[name]
    assert not any(c.kind is CorrectionKind.DROPPED for c in graph.corrections)


@pytest.mark.parametrize("name", NAMES)
def test_min_score_drops_the_false_detection_before_the_method(name: str) -> None:
    catalog, manual = load(name)
    graph = atsg.build(catalog, manual, min_score=0.5)
    assert graph.consistent, graph.warnings
    assert _fixes(graph) == CORRECTIONS_MIN_SCORE[name]
    assert [r[:4] for r in _sequence(graph)] == [r[:4] for r in SEQUENCES[name]]
    assert sum(r.below_min_score for r in graph.images) == (2 if name == "color-box" else 1)


def test_steel_rack_shelves_stay_put_by_the_rule_not_by_switching_regroup_off() -> None:
    catalog, manual = load("steel-rack")
    assert catalog.regroup
    off = atsg.build(dataclasses.replace(catalog, regroup=False), manual)
    assert _sequence(off) == _sequence(built("steel-rack")) == STEEL_RACK


def test_hands_follow_the_joined_part() -> None:
    hands = {u.part: u.hand for u in built("color-box").units}
    assert hands == {
        "dowel": "gripper", "cam_lock": "driver", "screw": "driver", "nail": "hammer", "top_board": "gripper",
        "bottom_board": "gripper", "side_panel": "gripper", "drawer_side": "gripper", "drawer_bottom": "gripper",
        "drawer_back": "gripper", "handle": "gripper", "back_panel": "gripper", "drawer_front": "gripper"}
    rack = {u.part: u.hand for u in built("steel-rack").units}
    assert rack == {"post": "gripper", "bolt": "wrench", "foot": "mallet", "shelf": "gripper"}
