"""Detection scoring (atsg.eval.detection) on tiny hand-made truths."""

from __future__ import annotations

from atsg.eval.detection import RunImage, score_detections
from atsg.eval.truth import Truth, TruthImage, TruthObject
from atsg.model import Detection, ImageKind

WHEEL = (10.0, 10.0, 50.0, 50.0)
REPEAT = (200.0, 20.0, 260.0, 80.0)  # the wheel again, larger, in a callout
HIDDEN = (100.0, 100.0, 140.0, 140.0)
TRUTH = Truth(150, (TruthImage("step-1", 1, (0, 0, 300, 200), "step", (
    TruthObject("wheel", WHEEL), TruthObject("wheel", REPEAT, inset=True), TruthObject("wheel", HIDDEN, False))),),
    ())


def run(*dets: Detection) -> list[RunImage]:
    return [RunImage("step-1", 1, (0, 0, 300, 200), ImageKind.STEP, 1, dets)]


def test_an_inset_repeat_is_neither_a_part_to_find_nor_a_false_one() -> None:
    found = score_detections(TRUTH, run(Detection("wheel", 0.9, WHEEL)))
    assert (found.total.tp, found.total.fp, found.total.fn, found.inset_hits) == (1, 0, 0, 0)
    also = score_detections(TRUTH, run(Detection("wheel", 0.9, WHEEL), Detection("wheel", 0.8, REPEAT)))
    assert (also.total.tp, also.total.fp, also.total.fn, also.inset_hits) == (1, 0, 0, 1)


def test_misses_false_detections_and_hidden_parts() -> None:
    none = score_detections(TRUTH, run())
    assert (none.total.tp, none.total.fp, none.total.fn) == (0, 0, 1)
    wrong = score_detections(TRUTH, run(Detection("wheel", 0.9, HIDDEN), Detection("seat", 0.9, WHEEL)))
    assert (wrong.total.tp, wrong.total.fp, wrong.total.fn) == (0, 1, 1)  # on a hidden part: neither way


def test_callout_evidence_is_matched_by_count_and_tallied_apart() -> None:
    # Two wheels drawn, one found by the detector; the callouts add two boxless wheels: one takes the
    # wheel the detector missed, the other the hidden one (neither way), and a third would be false.
    truth = Truth(150, (TruthImage("step-1", 1, (0, 0, 300, 200), "step", (
        TruthObject("wheel", WHEEL), TruthObject("wheel", (60.0, 10.0, 100.0, 50.0)),
        TruthObject("wheel", REPEAT, inset=True), TruthObject("wheel", HIDDEN, False))),), ())
    called = [Detection("wheel", 1.0, None, "callout") for _ in range(3)]
    got = score_detections(truth, run(Detection("wheel", 0.9, WHEEL), *called))
    assert (got.total.tp, got.total.fp, got.total.fn) == (2, 1, 0)
    by = {t.label: (t.tp, t.fp, t.fn) for t in got.by_origin}
    assert by == {"detector": (1, 0, 1), "callout": (1, 1, 1)}
    # a boxless detection of another origin is no evidence: a false positive
    other = score_detections(truth, run(Detection("wheel", 0.9, WHEEL), Detection("wheel", 1.0, None)))
    assert (other.total.tp, other.total.fp, other.total.fn) == (1, 1, 1)
