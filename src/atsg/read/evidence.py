"""Callouts as evidence, and the instruction images cut at the printed step numbers.

A callout's "Nx" with an article says that the step uses that hardware: where the detector found fewer
of the type ``a<article>`` in the step, detections of origin ``callout`` (no box) are added up to N;
pass 2 then reconciles with the inventory totals, as for any detection. What the detector found inside
a callout's zoom circle or frame is dropped first: the callout draws the step's hardware once more,
enlarged, and that drawing is no part drawn in the step.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

from ..ingest.model import PARTS, STEP, InstructionImage, Pixels
from ..model import Detection
from .model import INVENTORY, Callout, ManualText, Step

CALLOUT = "callout"


def _inside(box: tuple[float, float, float, float], offset: tuple[int, int], callout: Callout) -> bool:
    if callout.container is None:
        return False
    centre = ((box[0] + box[2]) / 2 + offset[0], (box[1] + box[3]) / 2 + offset[1])
    return callout.container.holds(centre)


def with_callouts(step: Step, found: Sequence[Detection], callouts: Sequence[Callout],
                  types: frozenset[str]) -> tuple[Detection, ...]:
    """Return a step image's detections (boxes in the image, which is ``step.region`` of its page) with
    what its callouts show dropped and its callouts' hardware topped up (see the module)."""
    mine = [c for c in callouts if c.step == step.number]
    offset = (step.region[0], step.region[1])
    kept = [d for d in found if d.box is None or not any(_inside(d.box, offset, c) for c in mine)]
    have = Counter(d.label for d in kept)
    out = list(kept)
    for c in mine:
        name = f"a{c.article}" if c.article is not None else None
        if name is None or name not in types:
            continue
        missing = c.count - have[name]
        if missing > 0:
            out.extend(Detection(name, 1.0, None, CALLOUT) for _ in range(missing))
            have[name] += missing
    return tuple(out)


def step_images(pages: Sequence[Pixels], read: ManualText) -> list[InstructionImage]:
    """Return the instruction images of a read manual: each inventory page whole (kind ``parts``), then
    one image per printed step, cut to its region and named ``step-K``; cover, info and end pages are
    left out (``reading.json`` says why)."""
    steps_of: dict[int, list[Step]] = {}
    for s in read.steps:
        steps_of.setdefault(s.page, []).append(s)
    out: list[InstructionImage] = []
    for kind, pixels in zip(read.kinds, pages, strict=True):
        h, w = pixels.shape[:2]
        name = f"page-{kind.page:03d}"
        if kind.kind == INVENTORY:
            out.append(InstructionImage.of(name, kind.page, (0, 0, w, h), pixels, PARTS, name, (w, h),
                                           read.dpi))
        for s in sorted(steps_of.get(kind.page, []), key=lambda s: s.number):
            x1, y1, x2, y2 = s.region
            out.append(InstructionImage.of(f"step-{s.number}", kind.page, s.region, pixels[y1:y2, x1:x2], STEP,
                                           name, (w, h), read.dpi))
    return out
