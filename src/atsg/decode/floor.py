"""Setting a detector to hand over its candidates down to a floor, and reading off its own thresholds.

Detectors keep what scores at or above their threshold; decoding wants the weaker candidates too,
with the threshold as the line between taking a candidate freely and taking it only to keep the ATSG
consistent. Detectors say how they threshold by their attributes: ``thresholds`` (a threshold per
type, as the template detector calibrates them) or ``threshold`` (one for all, as the onnx detector
has); one with neither (labels) hands over all it has, judged against :data:`DEFAULT_THRESHOLD`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

from ..detect.config import DetectorConfig
from ..model import Detection
from . import DEFAULT_THRESHOLD

FLOOR = 0.05  # absolute floor of a detector with one threshold (class scores, 0..1)
SHARE = 0.8  # floor of a detector with per-type thresholds, as a share of each (template match scores)


OWN = "decode_own_thresholds"  # where lower() keeps a detector's own thresholds, lowering it once


def lower(detector: Any, threshold: float | None = None) -> dict[str, float] | float:
    """Lower ``detector``'s thresholds to the floor, in place; return what they were (per type, or one),
    or ``threshold`` (the user's) when it has none of its own. Lowering a detector again (a batch's
    shared detector, once per manual) changes nothing and returns its own thresholds again."""
    own = getattr(detector, OWN, None)
    if own is not None:
        return dict(own) if isinstance(own, dict) else float(own)
    per_type = getattr(detector, "thresholds", None)
    if isinstance(per_type, dict):
        own = {str(k): float(v) for k, v in per_type.items()}
        config = getattr(detector, "config", None)
        if isinstance(config, DetectorConfig):
            # The template detector keeps its own choice first and explains the weaker matches away
            # after it: lowering its thresholds instead let a weak match take a kept part's pixels (the
            # bundled chair's back rest in its last step, which the plain run keeps).
            detector.config = dataclasses.replace(config, template=dataclasses.replace(config.template,
                                                                                       candidates=SHARE))
        else:
            detector.thresholds = {k: v * SHARE for k, v in per_type.items()}
        setattr(detector, OWN, own)
        return dict(own)
    one = getattr(detector, "threshold", None)
    if isinstance(one, float | int) and not isinstance(one, bool):
        detector.threshold = min(float(one), FLOOR)
        setattr(detector, OWN, float(one))
        return float(one)
    return DEFAULT_THRESHOLD if threshold is None else threshold


def kept(found: Sequence[tuple[Detection, ...]],
         thresholds: Mapping[str, float] | float) -> list[tuple[Detection, ...]]:
    """Return what the detector would have kept of its candidates ``found``: those at or above their
    threshold (what tells a parts-list page from a step, which the weak candidates would blur)."""
    def limit(label: str) -> float:
        return thresholds.get(label, DEFAULT_THRESHOLD) if isinstance(thresholds, Mapping) else thresholds

    return [tuple(d for d in dets if d.score >= limit(d.label)) for dets in found]
