"""Decoding against the ATSG, on hand-made candidate sets: what it must take, refuse and rescue."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from atsg.catalog import Catalog, parse_catalog
from atsg.decode import BELOW, TAKEN, decode
from atsg.errors import AtsgError, MissingActionError
from atsg.method import build
from atsg.method.pass1 import read_images
from atsg.model import Atsg, Detection, Image, ImageKind, Manual

from .corpus import CORPUS, load
from .handmade import RULED_STOOL
from .strategies import catalogs, manuals

STOOL = parse_catalog(RULED_STOOL)


def step(*dets: tuple[str, float]) -> tuple[Detection, ...]:
    return tuple(Detection(label, score, (10.0 * i, 0.0, 10.0 * i + 8, 8.0)) for i, (label, score) in enumerate(dets))


def manual(*images: tuple[Detection, ...]) -> Manual:
    return Manual(tuple(Image(f"step-{i + 1}", dets) for i, dets in enumerate(images)))


RING = step(("ring", 0.9), ("tag", 0.8))
TRUE = manual(step(("seat", 0.9), *[("leg", 0.8)] * 4), RING,
              step(("seat", 0.9), ("ring", 0.7), *[("screw", 0.6)] * 4))


def test_a_consistent_set_above_the_thresholds_is_taken_as_it_is() -> None:
    decoded = decode(STOOL, TRUE, 0.25)
    assert decoded.manual == TRUE
    assert all(v.taken and v.reason == TAKEN for v in decoded.verdicts)
    assert not decoded.fallbacks
    assert build(STOOL, decoded.manual).consistent


def test_a_part_past_the_catalog_count_is_refused() -> None:
    # Five legs where the catalog counts four: the weakest is refused, and says why.
    cands = manual(step(("seat", 0.9), *[("leg", 0.8)] * 4, ("leg", 0.5)), RING, TRUE.images[2].detections)
    decoded = decode(STOOL, cands, 0.25)
    refused = decoded.refused
    assert [(v.step, v.label, v.score) for v in refused] == [(1, "leg", 0.5)]
    assert "5 new leg in one image, but the catalog counts 4" in refused[0].reason
    assert decoded.manual == TRUE


def test_a_high_scoring_false_part_that_no_rule_joins_is_refused() -> None:
    # A false tag among the legs, scoring best of all: no rule joins a tag onto the seat.
    cands = manual(step(("seat", 0.9), *[("leg", 0.8)] * 4, ("tag", 0.95)), RING, TRUE.images[2].detections)
    with pytest.raises(MissingActionError):
        build(STOOL, cands)  # what the detector's own choice does
    decoded = decode(STOOL, cands, 0.25)
    assert [(v.step, v.label, v.score, v.reason) for v in decoded.refused] == [
        (1, "tag", 0.95, "refused: it would join tag onto seat, which no action rule knows")]
    assert decoded.manual == TRUE
    assert build(STOOL, decoded.manual).consistent


def test_an_image_that_shows_new_parts_keeps_its_best_one_below_the_threshold() -> None:
    # The legs of image 1 score below the threshold: the seat alone would join nothing.
    cands = manual(step(("seat", 0.9), ("leg", 0.15), ("leg", 0.2), ("screw", 0.05)), RING,
                   TRUE.images[2].detections)
    decoded = decode(STOOL, cands, 0.25)
    assert [(v.label, v.score) for v in decoded.rescued] == [("leg", 0.2)]
    assert [d.label for d in decoded.manual.images[0].detections] == ["seat", "leg"]
    reasons = [v.reason for v in decoded.verdicts if v.step == 1]
    assert reasons[0] == TAKEN and reasons[1] == reasons[3] == BELOW
    assert "taken below the threshold 0.25" in reasons[2]
    assert build(STOOL, decoded.manual).consistent  # the other three legs are count-added


def test_an_image_where_the_detector_kept_nothing_is_left_empty() -> None:
    # A parts list taken for a step, say: weak candidates only, which would make a unit.
    cands = Manual((Image("parts", step(("seat", 0.12), ("leg", 0.1))), *TRUE.images))
    decoded = decode(STOOL, cands, 0.25)
    assert decoded.manual.images[0].detections == () and not decoded.rescued


def test_a_parts_list_keeps_only_what_the_detector_kept() -> None:
    parts = Image("parts", step(("seat", 0.9), ("leg", 0.1), ("screw", 0.3)), ImageKind.PARTS)
    decoded = decode(STOOL, Manual((parts, *TRUE.images)), 0.25)
    assert [(d.label, d.score) for d in decoded.manual.images[0].detections] == [("seat", 0.9), ("screw", 0.3)]


def test_no_part_is_rescued_when_every_count_is_used_up() -> None:
    # The last image only turns the stool over: every part is built in, so nothing there can be new.
    cands = Manual((*TRUE.images, Image("step-4", step(("seat", 0.9), ("leg", 0.2), ("screw", 0.1)))))
    decoded = decode(STOOL, cands, 0.25)
    assert not decoded.rescued
    assert build(STOOL, decoded.manual).consistent


def test_nothing_is_forced_in_where_the_finished_product_is_only_turned_over() -> None:
    # Image 3 misses one screw, and image 4 turns the finished stool over: the detector keeps the seat, a
    # leg and a look-alike second seat there (past its count), and a screw head scores 0.2. Taking that
    # weak screw to make image 4 join something put the missed screw in the wrong image; left alone, pass
    # 2 adds it after the last screw unit, in image 3, as the truth has it.
    three = step(("seat", 0.9), ("ring", 0.7), *[("screw", 0.6)] * 3)
    over = Image("step-4", step(("seat", 0.9), ("leg", 0.8), ("seat", 0.7), ("screw", 0.2)))
    cands = Manual((*TRUE.images[:2], Image("step-3", three), over))
    decoded = decode(STOOL, cands, 0.25)
    assert not decoded.rescued
    assert units_of(build(STOOL, decoded.manual)) == units_of(build(STOOL, TRUE))


def test_where_assemblies_are_still_apart_an_image_keeping_only_built_parts_still_joins_them() -> None:
    # Image 3 keeps only the ring (the ring-and-tag assembly, built in image 2) and scores the seat below
    # the threshold: the seat's assembly and the ring's are apart, so the image joins them, taking the seat.
    cands = manual(TRUE.images[0].detections, RING, step(("seat", 0.2), ("ring", 0.7)),
                   step(("seat", 0.9), *[("screw", 0.6)] * 4))
    decoded = decode(STOOL, cands, 0.25)
    assert [(v.step, v.label) for v in decoded.rescued] == [(3, "seat")]
    assert ("place", "seat", "ring") in [(m, a, b) for _, m, a, b in units_of(build(STOOL, decoded.manual))]


def test_a_type_no_image_kept_is_taken_where_pass_2_could_not_add_it() -> None:
    # The tag scores below the threshold in the one image that shows it, and the screw (0.2) keeps that
    # image joining something: no image keeps a tag, and pass 2 would add it onto the seat, unknown.
    cands = manual(TRUE.images[0].detections, step(("ring", 0.9), ("tag", 0.1), ("screw", 0.2)),
                   TRUE.images[2].detections)
    decoded = decode(STOOL, cands, 0.25)
    assert len(decoded.repairs) == 1 and "tag was kept in no image" in decoded.repairs[0]
    assert [d.label for d in decoded.manual.images[1].detections] == ["ring", "tag"]
    assert [v.reason for v in decoded.rescued] == [
        "taken below the threshold 0.25: no image kept a tag, and pass 2 could not have added it"]
    assert build(STOOL, decoded.manual).consistent


def test_per_type_thresholds_and_the_greedy_fallback_is_reported() -> None:
    cands = manual(step(("seat", 0.9), *[("leg", 0.5)] * 4), RING, TRUE.images[2].detections)
    high = decode(STOOL, cands, {"leg": 0.6, "seat": 0.25, "ring": 0.25, "tag": 0.25, "screw": 0.25})
    assert [v.label for v in high.rescued] == ["leg"]  # one leg kept, so that image 1 joins something
    greedy = decode(STOOL, cands, 0.25, limit=1)
    assert len(greedy.fallbacks) == 3 and "decoded greedily" in greedy.fallbacks[0]
    assert greedy.manual == cands  # greedy finds the same consistent set here


def units_of(graph: Atsg) -> list[tuple[int, str, str, str]]:
    return [(u.image, u.motion, u.main, u.part) for u in graph.units]


def test_false_parts_early_do_not_use_up_the_count_of_the_true_ones_after_them() -> None:
    # Two false screws in image 1 (a parts list not told apart, a look-alike): the count of four is then
    # used up when the four true screws of image 3 come. Refused there, the stool lost its screws; taken,
    # pass 2 removes the two weakest of all six, the false ones.
    cands = manual(step(("seat", 0.9), *[("leg", 0.8)] * 4, ("screw", 0.4), ("screw", 0.45)), RING,
                   step(("seat", 0.9), ("ring", 0.7), *[("screw", 0.9)] * 4))
    decoded = decode(STOOL, cands, 0.25)
    assert not decoded.refused and decoded.manual == cands
    graph = build(STOOL, decoded.manual)
    assert graph.consistent and units_of(graph) == units_of(build(STOOL, TRUE))


def test_decoding_keeps_the_detectors_own_choice_where_its_own_builds_no_consistent_atsg() -> None:
    from atsg.decode import REVERTED, Decoded, _never_worse

    own = decode(STOOL, TRUE, 0.25)
    worse = manual(TRUE.images[0].detections, (), TRUE.images[2].detections)  # no ring, no tag: not consistent
    assert not consistent(STOOL, worse)
    kept = _never_worse(STOOL, TRUE, Decoded(worse, own.verdicts, ()), {}, 0.25)
    assert kept.manual == TRUE and kept.reverted == REVERTED
    assert all(v.taken and v.reason == TAKEN for v in kept.verdicts)
    assert _never_worse(STOOL, TRUE, own, {}, 0.25) == own  # a consistent decoding stays as it is


def pass1_facts(catalog: Catalog, manual: Manual) -> tuple[dict[tuple[int, str], int], list[tuple[str, str]]]:
    """Return the part instances pass 1 makes per image and type, and the pairs it joins."""
    p1 = read_images(catalog, manual)
    made: dict[tuple[int, str], int] = {}
    for inst in p1.instances:
        made[inst.image, inst.type] = made.get((inst.image, inst.type), 0) + 1
    return made, [(j.main, j.part) for j in p1.joins]


def test_a_repeated_step_is_replayed_as_pass_1_does_it_twice() -> None:
    # "2x" base onto seat makes two seat assemblies; a later image with two bases would then join seat onto
    # seat, which no rule knows: the replay must build both copies to see it (Hypothesis found it).
    catalog = parse_catalog({"product": "thing", "actions": [{"main": "*", "part": "base", "motion": "place"}],
                             "parts": {"base": {"role": "body", "rank": 0, "count": 2, "hand": "gripper"},
                                       "seat": {"role": "body", "rank": 1, "count": 2, "hand": "gripper"}}})
    twice = dataclasses.replace(Image("step-1", step(("base", 1.0), ("seat", 1.0))), repeat=2)
    decoded = decode(catalog, Manual((twice, Image("step-2", step(("base", 1.0), ("base", 1.0))))), 0.5)
    _, joins = pass1_facts(catalog, decoded.manual)
    assert ("seat", "seat") not in joins
    assert len(decoded.manual.images[1].detections) < 2


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_decoded_manuals_join_only_known_pairs_and_no_image_exceeds_a_count(data: st.DataObject) -> None:
    catalog = data.draw(catalogs(star=False))
    cands = data.draw(manuals(catalog, max_images=5, max_detections=7))
    assume(cands.steps)
    decoded = decode(catalog, cands, 0.5)
    for before, after in zip(cands.images, decoded.manual.images, strict=True):
        assert set(after.detections) <= set(before.detections)
    made, joins = pass1_facts(catalog, decoded.manual)
    # unless it kept the detector's own choice, which built a consistent ATSG where its own did not
    assert decoded.reverted or all(n <= catalog[t].count for (_, t), n in made.items())
    for main, part in joins:
        catalog.motion(main, part)  # every join the method makes is one the catalog knows
    assert len(decoded.verdicts) == sum(len(im.detections) for im in cands.steps)


THRESHOLD = 0.25


@st.composite
def candidates_of(draw: st.DrawFn, name: str) -> tuple[Catalog, Manual, Manual]:
    """A corpus manual as a detector's candidates: its detections, some pushed below the threshold
    (missed), with false candidates added above it and weak ones below; and what the detector keeps."""
    catalog, truth = load(name)
    images = []
    for im in truth.images:
        dets = [d if draw(st.integers(0, 9)) else dataclasses.replace(d, score=THRESHOLD / 2) for d in im.detections]
        for _ in range(draw(st.integers(0, 2))):
            label = draw(st.sampled_from(catalog.names))
            dets.insert(draw(st.integers(0, len(dets))), Detection(label, draw(st.sampled_from((0.1, 0.2, 0.3, 0.95)))))
        images.append(dataclasses.replace(im, detections=tuple(dets)))
    cands = Manual(tuple(images), truth.source)
    own = Manual(tuple(dataclasses.replace(im, detections=tuple(d for d in im.detections if d.score >= THRESHOLD))
                       for im in cands.images), cands.source)
    return catalog, cands, own


def consistent(catalog: Catalog, m: Manual) -> bool:
    try:
        return build(catalog, m).consistent
    except AtsgError:
        return False


@pytest.mark.slow
@settings(max_examples=40, deadline=None)
@given(st.sampled_from(sorted(CORPUS)).flatmap(candidates_of))
def test_decoding_never_makes_a_consistent_plain_run_inconsistent(case: tuple[Catalog, Manual, Manual]) -> None:
    catalog, cands, own = case
    decoded = decode(catalog, cands, THRESHOLD)
    if consistent(catalog, own):
        assert consistent(catalog, decoded.manual)


@pytest.mark.slow  # template matching on two drawn scenes, twice
def test_the_template_detector_hands_over_its_own_choice_and_weaker_candidates_after_it() -> None:
    # Lowered to decoding's floor, the detector must still report every part it keeps on its own (a weak
    # match explained away first once took the pixels of the bundled chair's back rest in its last step).
    from atsg.decode.floor import kept, lower
    from atsg.detect.chamfer import Template
    from atsg.detect.template import TemplateDetector

    from .test_detect import FAST, KINDS, draw, image_of, scenes

    def fresh() -> TemplateDetector:
        templates = tuple(Template.prepare(k, draw(k), FAST.chamfer) for k in KINDS)
        return TemplateDetector(templates, dict.fromkeys(KINDS, 0.9), FAST)  # strict: some parts fall below

    plain, low = fresh(), fresh()
    thresholds = lower(low)
    assert thresholds == dict.fromkeys(KINDS, 0.9) and low.thresholds == thresholds  # its own, unchanged
    images = [image_of(g) for g, _ in scenes()[:2]]
    own = [plain(im) for im in images]
    candidates = [low(im) for im in images]
    assert kept(candidates, thresholds) == own
    assert sum(map(len, candidates)) > sum(map(len, own))  # and weaker ones besides


def test_decode_json_reads_back_for_the_report_which_lists_what_decoding_changed() -> None:
    import json

    from atsg.decode.records import counts, decode_json
    from atsg.io.run_folder import parse_decode
    from atsg.report import render

    cands = manual(step(("seat", 0.9), ("leg", 0.15), ("leg", 0.2), ("tag", 0.95)), RING, TRUE.images[2].detections)
    decoded = decode(STOOL, cands, 0.25)
    record = parse_decode(json.loads(json.dumps(decode_json(decoded))))
    assert (record.candidates, record.taken) == (len(decoded.verdicts), sum(v.taken for v in decoded.verdicts))
    assert [(n.step, n.label, n.score, n.taken) for n in record.notes] == [(1, "leg", 0.2, True),
                                                                           (1, "tag", 0.95, False)]
    assert dict(counts(decoded))["refused"] == 1 and dict(counts(decoded))["taken_below_threshold"] == 1
    page = render(build(STOOL, decoded.manual), decoding=record)
    assert 'id="tab-decoding"' in page and "Decoding <small>2</small>" in page
    assert "it would join tag onto seat, which no action rule knows" in page
    assert 'id="tab-decoding"' not in render(build(STOOL, decoded.manual))


def test_a_detector_lowered_again_keeps_its_own_thresholds() -> None:
    # A batch makes one detector for all the manuals of a catalog and lowers it for each.
    from types import SimpleNamespace

    from atsg.decode.floor import FLOOR, SHARE, lower

    one = SimpleNamespace(threshold=0.4)
    assert lower(one) == lower(one) == 0.4 and one.threshold == FLOOR
    per_type = SimpleNamespace(thresholds={"seat": 0.5})
    assert lower(per_type) == lower(per_type) == {"seat": 0.5} and per_type.thresholds == {"seat": 0.5 * SHARE}
    assert lower(SimpleNamespace(), 0.3) == 0.3
