"""The paper's office-chair results (spec, "Reference results"), exactly."""

from __future__ import annotations

import filecmp
import json
from typing import Any

import pytest

from atsg.model import Atsg, UnitOrigin
from tests.corpus import EXAMPLES, REFERENCE, built

EXPECTED: dict[str, Any] = json.loads((EXAMPLES / "office-chair/expected.json").read_text())
COLUMNS = EXPECTED["stats_columns"][1:]


def _sequence(graph: Atsg) -> list[list[Any]]:
    return [[u.image, u.motion, u.main, u.part] for u in graph.units]


@pytest.mark.parametrize("name", ["office-chair", "office-chair-undetected"])
def test_unit_sequence_and_final_product(name: str) -> None:
    graph = built(name)
    assert graph.consistent and graph.warnings == ()
    assert _sequence(graph) == EXPECTED["sequence"]
    assert graph.final is not None
    assert graph.final.main == EXPECTED["product"]["main"]
    assert dict(graph.final.parts) == EXPECTED["product"]["parts"]


def test_table_ii_and_iii_per_image_and_entire() -> None:
    stats = built("office-chair").stats
    rows = [[r.image, *(getattr(r.totals, c) for c in COLUMNS)] for r in stats.images]
    assert rows == EXPECTED["stats_yolo"]
    assert {c: getattr(stats.entire, c) for c in COLUMNS} == EXPECTED["entire_yolo"]


def test_hands_follow_the_joined_part() -> None:
    hands = [(u.part, u.hand) for u in built("office-chair").units]
    assert all(h == ("wrench" if p == "screw" else "gripper") for p, h in hands)


def test_fifth_caster_is_regrouped_into_image_4() -> None:
    units = built("office-chair").units
    regrouped = [u for u in units if u.origin is UnitOrigin.REGROUPED]
    assert [(u.image, u.part) for u in regrouped] == [(4, "caster")]
    assert "image 5" in regrouped[0].provenance
    fixes = [(c.kind.value, c.image, c.type) for c in built("office-chair").corrections if c.kind == "regrouped"]
    assert fixes == [("regrouped", 4, "caster")]


def test_false_detections_removed_by_count() -> None:
    graph = built("office-chair")
    removed = sorted((c.image, c.type) for c in graph.corrections if c.kind == "removed")
    assert removed == [(2, "screw"), (5, "cylinder")]
    assert [dict(r.count_removed_parts) for r in graph.stats.images] == [{}, {"screw": 1}, {}, {}, {"cylinder": 1}, {}]


def test_table_iv_gives_the_identical_graph_with_casters_added() -> None:
    yolo, hidden = built("office-chair"), built("office-chair-undetected")
    assert _sequence(hidden) == _sequence(yolo)
    assert [(r.totals.object_nodes, r.totals.motion_nodes, r.totals.hand_nodes) for r in hidden.stats.images] == [
        (r.totals.object_nodes, r.totals.motion_nodes, r.totals.hand_nodes) for r in yolo.stats.images]
    assert hidden.stats.entire.object_nodes == yolo.stats.entire.object_nodes == 35
    added = {str(r.image): dict(r.count_added_parts) for r in hidden.stats.images if r.count_added_parts}
    assert added == EXPECTED["count_added_undetected"]
    assert [u.origin for u in hidden.units if u.image == 4] == [UnitOrigin.DETECTED] + [UnitOrigin.COUNT_ADDED] * 4


@pytest.mark.skipif(not REFERENCE.is_dir(), reason="shared/reference is not beside this checkout")
@pytest.mark.parametrize("name", ["catalog.yaml", "detections-yolo.json", "detections-undetected.json",
                                  "expected.json"])
def test_bundled_example_is_identical_to_the_reference(name: str) -> None:
    assert filecmp.cmp(EXAMPLES / "office-chair" / name, REFERENCE / name, shallow=False)
