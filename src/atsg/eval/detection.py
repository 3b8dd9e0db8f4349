"""Detection quality against ground truth: precision and recall per part type at IoU 0.5.

The run's instruction images need not be the truth's (the gutter split may cut differently), so
images are first paired by where they lie: same page, overlapping by half the smaller region. Boxes are
compared in page pixels. A detection in an image that pairs with no true image is a false positive;
a visible true object in an image no run image pairs with is missed. Detections that fall on an
invisible true object (a part hidden behind another) count neither way, and neither do those that fall
on an inset's repeat of a part (a callout), which are counted apart: it is a drawing of a part, but no
part of its own, so a detector that leaves it out (the template detector does) misses nothing.

Detections of origin ``callout`` (added because a callout's "Nx" names the hardware a step uses; they
have no box) are matched by count, after the drawn ones: each takes a true object of its type that no
detection matched (a visible one first; one hidden behind a part counts neither way), else it is a false
positive. The score also tallies each origin apart (``by_origin``): a drawn detection and a callout's
evidence are not equally sure, and a run that tops up most hardware from callouts should say so.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..detect.nms import iou
from ..model import Box, Detection, ImageKind
from .truth import Truth, TruthImage

Region = tuple[int, int, int, int]
CALLOUT = "callout"  # the origin of a detection a callout added (atsg.read.evidence)


@dataclass(frozen=True, slots=True)
class RunImage:
    """One instruction image of a run, as ``images.json`` and ``detections.json`` recorded it."""

    name: str
    page: int
    region: Region
    kind: ImageKind
    step: int | None
    detections: tuple[Detection, ...]


@dataclass(frozen=True, slots=True)
class Tally:
    """True positives, false positives and misses of one part type (or of all)."""

    label: str
    tp: int = 0
    fp: int = 0
    fn: int = 0

    @property
    def precision(self) -> float:
        return self.tp / (self.tp + self.fp) if self.tp + self.fp else 1.0

    @property
    def recall(self) -> float:
        return self.tp / (self.tp + self.fn) if self.tp + self.fn else 1.0


@dataclass(frozen=True, slots=True)
class DetectionScore:
    """Per-type tallies, their sum, the image pairing (truth index, run index), and how many detections
    matched a part's repeat in an inset (callout): a drawing of a part but no part of its own, so
    neither a true nor a false positive, and an inset missed is no false negative."""

    classes: tuple[Tally, ...]
    total: Tally
    pairs: tuple[tuple[int, int], ...]
    unpaired_truth: tuple[int, ...]
    unpaired_run: tuple[int, ...]
    inset_hits: int
    by_origin: tuple[Tally, ...] = ()  # per origin (label: ``detector``, ``callout``): its true and false
    # positives, and as misses the true objects it did not find (its recall: the share it found)


def _fbox(r: Region) -> Box:
    return (float(r[0]), float(r[1]), float(r[2]), float(r[3]))


def _area(b: Box) -> float:
    return max(0.0, b[2] - b[0]) * max(0.0, b[3] - b[1])


def _union_area(a: Box, b: Box) -> float:
    w = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    h = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    return _area(a) + _area(b) - w * h


def pair_images(truth: Sequence[TruthImage], run: Sequence[RunImage], threshold: float = 0.5) -> list[tuple[int, int]]:
    """Return (truth index, run index) pairs of images on the same page whose overlap covers at least
    ``threshold`` of the smaller region, each image in at most one pair, best IoU first."""
    cands = []
    for i, t in enumerate(truth):
        for j, r in enumerate(run):
            if t.page == r.page:
                a, b = _fbox(t.region), _fbox(r.region)
                inter = iou(a, b) * _union_area(a, b)
                # Overlap of the smaller region: a run region that leaves out a step number still pairs.
                if inter >= threshold * min(_area(a), _area(b)):
                    cands.append((iou(a, b), i, j))
    used_t: set[int] = set()
    used_r: set[int] = set()
    pairs = []
    for _, i, j in sorted(cands, reverse=True):
        if i not in used_t and j not in used_r:
            used_t.add(i)
            used_r.add(j)
            pairs.append((i, j))
    return sorted(pairs)


def _on_page(box: Box, region: Region) -> Box:
    return (box[0] + region[0], box[1] + region[1], box[2] + region[0], box[3] + region[1])


def score_detections(truth: Truth, run: Sequence[RunImage], *, threshold: float = 0.5,
                     kinds: tuple[str, ...] = ("step",)) -> DetectionScore:
    """Return precision and recall per type over the images of ``kinds`` (the assembly steps by
    default: the parts list is where the templates were cut, so it says little)."""
    pairs = pair_images(truth.images, run)
    tallies: dict[str, list[int]] = {}
    origins: dict[str, list[int]] = {}
    inset_hits = 0

    def tally(label: str, k: int, origin: str | None = None) -> None:
        tallies.setdefault(label, [0, 0, 0])[k] += 1
        if origin is not None:
            origins.setdefault(origin, [0, 0, 0])[k] += 1

    paired_t = {i for i, _ in pairs}
    paired_r = {j for _, j in pairs}
    for i, t in enumerate(truth.images):
        if t.kind in kinds and i not in paired_t:
            for o in t.objects:
                if o.visible and not o.inset:
                    tally(o.label, 2)
    for j, r in enumerate(run):
        if j not in paired_r and r.kind in kinds:
            for d in r.detections:
                tally(d.label, 1, d.origin)
    for i, j in pairs:
        t, r = truth.images[i], run[j]
        if t.kind not in kinds:
            continue
        objs = [(o, _on_page(o.box, t.region)) for o in t.objects]
        taken: set[int] = set()
        drawn = [d for d in r.detections if d.box is not None]
        for d in sorted(drawn, key=lambda d: -d.score):
            assert d.box is not None
            box = _on_page(d.box, r.region)
            best, best_k = threshold, -1
            for k, (o, ob) in enumerate(objs):
                if k in taken or o.label != d.label:
                    continue
                v = iou(box, ob)
                if v >= best:
                    best, best_k = v, k
            if best_k < 0:
                tally(d.label, 1, d.origin)
                continue
            taken.add(best_k)
            o = objs[best_k][0]
            if o.inset:
                inset_hits += 1  # a drawing of a part, but no part of its own: counted apart
            elif o.visible:
                tally(d.label, 0, d.origin)
        for d in r.detections:
            if d.box is not None:
                continue
            free = [k for k, (o, _) in enumerate(objs) if k not in taken and not o.inset and o.label == d.label
                    and d.origin == CALLOUT]
            if not free:
                tally(d.label, 1, d.origin)
                continue
            k = min(free, key=lambda k: not objs[k][0].visible)  # a visible one first
            taken.add(k)
            if objs[k][0].visible:
                tally(d.label, 0, d.origin)
        for k, (o, _) in enumerate(objs):
            if o.visible and not o.inset and k not in taken:
                tally(o.label, 2)
    classes = tuple(Tally(label, *v) for label, v in sorted(tallies.items()))
    total = Tally("all", sum(c.tp for c in classes), sum(c.fp for c in classes), sum(c.fn for c in classes))
    found = total.tp + total.fn
    by_origin = tuple(Tally(origin, tp, fp, found - tp) for origin, (tp, fp, _) in sorted(origins.items()))
    return DetectionScore(classes, total, tuple(pairs), tuple(sorted(set(range(len(truth.images))) - paired_t)),
                          tuple(sorted(set(range(len(run))) - paired_r)), inset_hits, by_origin)
