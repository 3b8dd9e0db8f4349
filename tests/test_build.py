"""Each rule of the method on a tiny hand-made manual (spec, "Pass 1" and "Pass 2")."""

from __future__ import annotations

import pytest

from atsg import build
from atsg.errors import EmptyManualError, MissingActionError
from atsg.method.collate import collate
from atsg.method.pass1 import Pass1
from atsg.method.state import Join
from atsg.model import CorrectionKind, Detection, Image, ImageKind, Instance, Manual, UnitOrigin
from tests.handmade import CABINET, catalog, manual


def seq(graph: object) -> list[tuple[int, str, str, str]]:
    return [(u.image, u.motion, u.main, u.part) for u in getattr(graph, "units")]  # noqa: B009


def test_most_specific_action_rule_wins() -> None:
    c = catalog()
    assert c.motion("side", "door") == "hinge"  # exact pair
    assert c.motion("side", "screw") == "screw"  # exact part beats exact main
    assert c.motion("side", "shelf") == "attach"  # exact main beats */*
    assert c.motion("top", "shelf") == "place"  # */*


def test_body_parts_by_rank_then_fasteners_by_position() -> None:
    g = build(catalog(), manual("screw shelf side top screw shelf screw side screw door"))
    assert g.consistent
    assert [u.part for u in g.units] == ["side", "top", "shelf", "shelf", "door", "screw", "screw", "screw", "screw"]
    assert {u.main for u in g.units} == {"side"}


def test_main_tie_goes_to_the_larger_assembly_then_the_earlier_position() -> None:
    g = build(catalog(), manual("side shelf", "side side shelf shelf top door screw screw screw screw"))
    assert g.consistent
    # Image 2: the present side (2 parts) outranks the new side of equal rank.
    assert {u.main_root for u in g.units if u.image == 2} == {g.units[0].main_root}
    # Two new sides of equal size: the earlier one is the main.
    g = build(catalog(), manual("shelf side side top shelf door screw screw screw screw"))
    assert {u.main_root for u in g.units} == {1}


def test_fastener_only_image_fastens_what_was_just_built() -> None:
    g = build(catalog(), manual("side side top shelf shelf door", "screw screw screw screw"))
    assert g.consistent
    assert seq(g)[-4:] == [(2, "screw", "side", "screw")] * 4


def test_repeated_operation_is_not_regrouped() -> None:
    # A second shelf in a later image (drawn beside the first), with nothing new beside it, is a
    # repeated step on purpose.
    g = build(catalog(), manual("side side shelf", "side shelf shelf", "side top door screw screw screw screw"))
    assert [u.origin for u in g.units] == [UnitOrigin.DETECTED] * len(g.units)
    assert (2, "attach", "side", "shelf") in seq(g)


def test_late_drawn_part_beside_a_new_type_is_regrouped_unless_disabled() -> None:
    images = ("side side shelf", "side side shelf shelf top", "side door screw screw screw screw")
    g = build(catalog(), manual(*images))
    assert [(u.image, u.part) for u in g.units if u.origin is UnitOrigin.REGROUPED] == [(1, "shelf")]
    off = build(catalog(regroup=False), manual(*images))
    assert [u.origin for u in off.units] == [UnitOrigin.DETECTED] * len(off.units)
    assert (2, "attach", "side", "shelf") in seq(off)


def test_incorporated_parts_are_not_new_and_hidden_ones_are_inherited() -> None:
    g = build(catalog(), manual("side side shelf shelf", "side shelf top", "side door screw screw screw screw"))
    assert g.consistent
    image2 = g.stats.images[1]
    assert dict(image2.removed_parts) == {"shelf": 1}  # the drawn shelf is one it already holds
    assert dict(image2.added_parts) == {"side": 1, "shelf": 1}  # held but not drawn


def test_excess_removes_lowest_score_then_latest() -> None:
    det = [Detection("side"), Detection("side"), Detection("top"), Detection("shelf", 0.4), Detection("shelf"),
           Detection("door"), Detection("shelf", 0.9)] + [Detection("screw")] * 4
    g = build(catalog(), Manual((Image("a", tuple(det)),)))
    removed = [c for c in g.corrections if c.kind is CorrectionKind.REMOVED]
    assert [(c.type, g.instances[c.instance].position) for c in removed] == [("shelf", 3)]
    assert g.consistent


def test_shortage_is_added_after_the_last_unit_of_its_type() -> None:
    g = build(catalog(), manual("side side shelf", "side top door screw screw screw screw"))
    added = [u for u in g.units if u.origin is UnitOrigin.COUNT_ADDED]
    assert [(u.image, u.part) for u in added] == [(1, "shelf")]
    assert g.units.index(added[0]) == 2  # right after image 1's shelf
    assert g.consistent


def test_a_type_never_seen_is_joined_to_the_final_product_with_a_warning() -> None:
    g = build(catalog(), manual("side side shelf shelf top screw screw screw screw"))
    assert g.units[-1].part == "door" and g.units[-1].origin is UnitOrigin.COUNT_ADDED
    assert any("door was never seen" in w for w in g.warnings)
    assert g.consistent


def test_a_stray_lone_part_is_dropped_first_with_a_warning() -> None:
    g = build(catalog(), manual("side side shelf shelf top door screw screw screw screw", "", "door"))
    assert g.consistent  # the door in image 3 was the finished cabinet's, not a new one
    g2 = build(catalog(), manual("side side shelf shelf top screw screw screw screw", "door"))
    dropped = [c for c in g2.corrections if c.kind is CorrectionKind.DROPPED]
    assert [(c.type, c.image) for c in dropped] == [("door", 2)]
    assert any("image 2: dropped a lone door" in w for w in g2.warnings)


def test_two_assemblies_that_never_merge_do_not_converge() -> None:
    g = build(catalog(), manual("side shelf screw screw", "side shelf top door screw screw"))
    # Image 2's side is matched to image 1's assembly: converges. Now keep them apart:
    assert g.consistent
    apart = build(catalog(parts={**CABINET["parts"], "side": {**CABINET["parts"]["side"], "count": 1}}),
                  manual("side shelf shelf screw screw", "top door screw screw"))
    assert not apart.consistent
    assert any("does not converge" in w for w in apart.warnings)


def test_a_chain_root_is_never_removed_the_conflict_is_reported() -> None:
    c = catalog(parts={**CABINET["parts"], "top": {**CABINET["parts"]["top"], "count": 1}})
    insts = (Instance(0, "top", 1, 0, 1.0), Instance(1, "shelf", 1, 1, 1.0),
             Instance(2, "top", 2, 0, 0.1), Instance(3, "shelf", 2, 1, 1.0))
    joins = (Join(1, 1, 0, 1, "top", "shelf", UnitOrigin.DETECTED, ""),
             Join(2, 2, 2, 3, "top", "shelf", UnitOrigin.DETECTED, ""))
    fixed = collate(c, Pass1(joins, insts, (), (), ()))
    assert fixed.conflict
    assert not any(x.kind is CorrectionKind.REMOVED and x.type == "top" for x in fixed.corrections)
    assert any("root an assembly chain" in w for w in fixed.warnings)


def test_min_score_drops_weak_detections_before_the_method() -> None:
    det = [Detection("side"), Detection("side"), Detection("top"), Detection("shelf"), Detection("shelf"),
           Detection("door"), Detection("shelf", 0.2)] + [Detection("screw")] * 4
    m = Manual((Image("a", tuple(det)),))
    g = build(catalog(), m, min_score=0.5)
    assert g.consistent and not g.corrections and g.images[0].below_min_score == 1


def test_parts_pages_are_skipped_and_steps_numbered_from_one() -> None:
    m = Manual((Image("parts", (Detection("door"),), ImageKind.PARTS),
                Image("s1", tuple(Detection(x) for x in ["side", "side", "top", "shelf", "shelf", "door"])),
                Image("s2", tuple(Detection("screw") for _ in range(4)))))
    g = build(catalog(), m)
    assert g.consistent and [r.name for r in g.images] == ["s1", "s2"] and g.units[-1].image == 2


def test_an_empty_manual_is_an_error() -> None:
    with pytest.raises(EmptyManualError):
        build(catalog(), Manual(()))
    with pytest.raises(EmptyManualError):
        build(catalog(), Manual((Image("p", (), ImageKind.PARTS),)))


def test_a_pair_without_rule_names_the_pair() -> None:
    c = catalog(actions=[{"main": "side", "part": "shelf", "motion": "attach"}])
    with pytest.raises(MissingActionError, match="'top' onto 'side'"):
        build(c, manual("side top"))


def test_a_fastener_only_image_fastens_the_assembly_shown_last() -> None:
    # Image 3 shows the side assembly again after image 2 built the door assembly: "most recently
    # changed" counts an assembly's own detection, so image 4's screws go onto the side assembly.
    c = catalog(parts={**CABINET["parts"], "door": {**CABINET["parts"]["door"], "rank": 6}})
    g = build(c, manual("side side top", "door shelf shelf", "side", "screw screw screw screw", "side door"))
    screwed = {u.main for u in g.units if u.part == "screw"}
    assert screwed == {"side"}
