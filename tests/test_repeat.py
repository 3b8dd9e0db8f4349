"""Repeated steps ("2x" beside a step) on tiny hand-made manuals, one case at a time (spec, "Repeated
steps", cases a, b, c)."""

from __future__ import annotations

from dataclasses import replace

from atsg import build
from atsg.model import Atsg, CorrectionKind, Detection, Manual, UnitOrigin
from tests.handmade import CABINET, catalog, manual, repeated, stool


def units(g: Atsg) -> list[tuple[int, str, str, str]]:
    """(image, main, part, origin) of every unit, in execution order."""
    return [(u.image, u.main, u.part, u.origin.value) for u in g.units]


def chains(g: Atsg, image: int) -> list[int]:
    """The main root of each unit of ``image``, in order."""
    return [u.main_root for u in g.units if u.image == image]


def test_without_a_repeat_nothing_changes() -> None:
    m = manual("frame leg leg screw screw", "seat frame")
    assert build(stool(frame=1, leg=2, rung=0, screw=2), repeated(m)) == build(stool(frame=1, leg=2, rung=0,
                                                                                        screw=2), m)


def test_case_a_a_sub_assembly_from_new_parts_is_built_n_times() -> None:
    m = repeated(manual("frame leg leg screw screw", "seat frame frame screw screw screw screw"), step_1=2)
    g = build(stool(rung=0), m)
    assert g.consistent, g.warnings
    first = [(1, "frame", "leg", "detected")] * 2 + [(1, "frame", "screw", "detected")] * 2
    again = [(1, "frame", "leg", "repeated")] * 2 + [(1, "frame", "screw", "repeated")] * 2
    assert units(g)[:8] == first + again
    # Two frames, each its own chain with its own holding hand; image 2 finds both present.
    a, b = chains(g, 1)[0], chains(g, 1)[-1]
    assert a != b and chains(g, 1) == [a] * 4 + [b] * 4
    assert len({u.holding_node for u in g.units if u.image == 1}) == 2
    assert {u.part_root for u in g.units if u.image == 2 and u.part == "frame"} == {a, b}
    copy = [u for u in g.units if u.origin is UnitOrigin.REPEATED]
    assert all(u.provenance.startswith("copy 2 of 2 of image 1") for u in copy)
    # The copies' instances stand for the same detections, with the same scores.
    inst = {s.id: s for s in g.instances}
    assert sorted((inst[u.part_root].position, inst[u.part_root].origin.value) for u in copy) == [
        (1, "repeated"), (2, "repeated"), (3, "repeated"), (4, "repeated")]
    assert inst[b].position == 0 and inst[b].origin is UnitOrigin.REPEATED
    assert g.final is not None and dict(g.final.parts) == {"seat": 1, "frame": 2, "leg": 4, "screw": 8}


def test_case_a_three_times_gives_three_live_assemblies_in_copy_order() -> None:
    m = repeated(manual("frame leg", "seat frame frame frame"), step_1=3)
    g = build(stool(frame=3, leg=3, rung=0, screw=0), m)
    assert g.consistent, g.warnings
    roots = chains(g, 1)
    assert len(set(roots)) == 3 and roots == sorted(roots)
    # Image 2 draws three frames: the most recently changed (copy 3) is matched first, and all three join.
    assert [u.part for u in g.units if u.image == 2] == ["frame"] * 3
    assert [u.provenance[:16] for u in g.units if u.origin is UnitOrigin.REPEATED] == [
        "copy 2 of 3 of i", "copy 3 of 3 of i"]


def test_case_b_a_step_on_one_of_n_assemblies_is_done_on_each() -> None:
    m = repeated(manual("frame leg leg", "frame rung screw screw", "seat frame frame screw screw screw screw"),
                 step_1=2, step_2=2)
    g = build(stool(), m)
    assert g.consistent, g.warnings
    first_frame, second_frame = chains(g, 1)[0], chains(g, 1)[-1]
    # Image 2 draws one frame: the most recently changed (copy 2 of image 1) is present; copy 2 of image 2
    # is done on the other frame, right after.
    assert chains(g, 2) == [second_frame] * 3 + [first_frame] * 3
    assert [(u.part, u.origin.value) for u in g.units if u.image == 2] == [
        ("rung", "detected"), ("screw", "detected"), ("screw", "detected"),
        ("rung", "repeated"), ("screw", "repeated"), ("screw", "repeated")]
    assert g.final is not None and dict(g.final.parts) == {"seat": 1, "frame": 2, "leg": 4, "rung": 2, "screw": 8}


def test_case_b_when_a_new_part_outranks_the_present_assembly_each_copy_gets_its_own() -> None:
    # Each of the two frames goes onto a seat of its own (two seats, say two benches of a pair).
    m = repeated(manual("frame leg", "seat frame"), step_1=2, step_2=2)
    g = build(stool(seat=2, frame=2, leg=2, rung=0, screw=0), m)
    assert [(u.main, u.part, u.origin.value) for u in g.units if u.image == 2] == [
        ("seat", "frame", "detected"), ("seat", "frame", "repeated")]
    assert len(set(chains(g, 2))) == 2
    assert not g.consistent and any("does not converge" in w for w in g.warnings)  # two products, as drawn


def test_case_c_the_other_side_on_the_same_assembly() -> None:
    m = repeated(manual("side top side", "side shelf screw screw", "side door"), step_2=2)
    g = build(catalog(), m)
    assert g.consistent, g.warnings
    root = g.units[0].main_root
    assert chains(g, 2) == [root] * 6
    assert [(u.part, u.origin.value) for u in g.units if u.image == 2] == [
        ("shelf", "detected"), ("screw", "detected"), ("screw", "detected"),
        ("shelf", "repeated"), ("screw", "repeated"), ("screw", "repeated")]


def test_case_c_a_present_assembly_joined_in_the_step_is_not_repeated() -> None:
    m = repeated(manual("frame leg leg", "seat", "seat frame rung screw"), step_3=2)
    g = build(stool(frame=1, leg=2, screw=2), m)
    assert g.consistent, g.warnings
    assert [(u.part, u.origin.value) for u in g.units if u.image == 3] == [
        ("frame", "detected"), ("rung", "detected"), ("screw", "detected"),
        ("rung", "repeated"), ("screw", "repeated")]


def test_case_c_one_assembly_but_fewer_than_n_of_its_type() -> None:
    # One frame is live, the step says 2x: done twice on that frame (case b needs two frames).
    m = repeated(manual("frame leg", "frame leg leg"), step_2=2)  # one leg drawn is the one it holds
    g = build(stool(frame=1, leg=3, rung=0, screw=0, seat=1), replace(m, images=(*m.images,
                                                                                 *manual("seat frame").images)))
    assert [(u.main, u.part, u.origin.value) for u in g.units if u.image == 2] == [
        ("frame", "leg", "detected"), ("frame", "leg", "repeated")]
    assert g.consistent, g.warnings


def test_case_c_a_fastener_only_step_fastens_the_assembly_just_built_again() -> None:
    m = repeated(manual("side side top shelf shelf door", "screw screw"), step_2=2)
    g = build(catalog(), m)
    assert g.consistent, g.warnings
    assert [(u.main, u.part, u.origin.value) for u in g.units if u.image == 2] == [
        ("side", "screw", "detected")] * 2 + [("side", "screw", "repeated")] * 2


def test_regrouping_never_moves_a_copy() -> None:
    # Image 2 draws a new shelf beside the one held and a first top: the new shelf was drawn late and
    # moves to image 1, its copy stays in image 2 with the copy of the top.
    parts = CABINET["parts"]
    cabinet = catalog(parts={"side": {**parts["side"], "count": 1}, "top": {**parts["top"], "count": 2},
                             "shelf": {**parts["shelf"], "count": 3}},
                      actions=[{"main": "*", "part": "*", "motion": "place"}])
    g = build(cabinet, repeated(manual("side shelf", "side shelf shelf top"), step_2=2))
    assert g.consistent, g.warnings
    assert units(g) == [(1, "side", "shelf", "detected"), (1, "side", "shelf", "regrouped"),
                        (2, "side", "top", "detected"), (2, "side", "top", "repeated"),
                        (2, "side", "shelf", "repeated")]
    assert [c.kind for c in g.corrections] == [CorrectionKind.REGROUPED]


def test_pass_2_removes_a_false_detection_and_its_copies_by_their_shared_score() -> None:
    m = manual("frame leg", "seat frame frame")
    weak = replace(m.images[0], detections=(*m.images[0].detections, Detection("leg", 0.2)), repeat=2)
    g = build(stool(leg=2, rung=0, screw=0), Manual((weak, m.images[1])))
    assert g.consistent, g.warnings
    removed = [c for c in g.corrections if c.kind is CorrectionKind.REMOVED]
    assert [(c.type, c.image) for c in removed] == [("leg", 1), ("leg", 1)]
    assert {s.score for s in g.instances if s.id in {c.instance for c in removed}} == {0.2}
    assert g.stats.images[0].totals.count_removed == 2


def test_pass_2_adds_a_part_missed_in_a_repeated_step_after_its_last_copy() -> None:
    m = repeated(manual("frame leg", "seat frame frame"), step_1=2)
    g = build(stool(leg=3, rung=0, screw=0), m)  # each frame has two legs; the drawing showed one
    assert g.consistent, g.warnings
    assert units(g)[:3] == [(1, "frame", "leg", "detected"), (1, "frame", "leg", "repeated"),
                            (1, "frame", "leg", "count-added")]


def test_table_ii_counts_the_copies_in_their_image() -> None:
    m = repeated(manual("frame leg leg screw screw", "seat frame frame screw screw screw screw"), step_1=2)
    row = build(stool(rung=0), m).stats.images[0].totals
    # Two chains of four units each: 4 units, 5 leaves + 4 outputs per chain... per chain 1 + 4 + 4 objects.
    assert (row.motion_nodes, row.object_nodes, row.hand_nodes) == (8, 18, 10)


def test_the_images_repeat_and_step_are_on_the_record() -> None:
    m = repeated(manual("frame leg", "seat frame frame"), step_1=2)
    m = replace(m, images=(replace(m.images[0], step=7, page=2), m.images[1]))
    g = build(stool(leg=2, rung=0, screw=0), m)
    assert [(r.repeat, r.step) for r in g.images] == [(2, 7), (1, None)]


def test_a_new_part_of_the_present_type_is_not_an_assembly_to_do_the_step_on_again() -> None:
    # Image 2 shows the live frame and a new one, both joined to a new seat, 2x: the new frame is the
    # image's own (joined in copy 1), so this is case c, not case b on the new frame.
    m = repeated(manual("frame", "frame frame seat"), step_2=2)
    g = build(stool(frame=3, leg=0, rung=0, screw=0), m)
    assert [(u.main, u.part, u.origin.value) for u in g.units] == [
        ("seat", "frame", "detected"), ("seat", "frame", "detected"), ("seat", "frame", "repeated")]
    assert g.consistent, g.warnings


def test_a_part_regrouped_into_a_repeated_step_follows_the_last_copy_of_its_type() -> None:
    # Found by the random-manual property: image 1 ("2x") joins a frame and a leg onto the panel, image 3
    # draws a frame as new, moved back after the last frame unit on the panel: the second copy's. That
    # copy then still joins its bodies by rank (frame, frame, leg), as the property checks per copy.
    from tests.test_properties import check_units

    cat = catalog(parts={"panel": {"role": "body", "rank": 1, "count": 1, "hand": "gripper"},
                         "frame": {"role": "body", "rank": 0, "count": 3, "hand": "gripper"},
                         "leg": {"role": "body", "rank": -1, "count": 2, "hand": "gripper"}},
                  actions=[{"main": "panel", "part": "*", "motion": "place"}])
    g = build(cat, repeated(manual("frame leg panel", "", "frame frame frame"), step_1=2))
    assert units(g)[:5] == [(1, "panel", "frame", "detected"), (1, "panel", "leg", "detected"),
                            (1, "panel", "frame", "repeated"), (1, "panel", "frame", "regrouped"),
                            (1, "panel", "leg", "repeated")]
    check_units(g, cat)
