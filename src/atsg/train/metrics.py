"""Mean average precision at IoU 0.5 (all-point interpolated, as PASCAL VOC since 2010), in numpy.

Plain values in, plain values out, so that training, the benchmark and the tests score alike.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..detect.nms import iou
from .samples import Box

Found = tuple[int, float, Box]  # class, score, box
Truth = tuple[int, Box]  # class, box


def average_precision(found: Sequence[Sequence[Found]], truth: Sequence[Sequence[Truth]], cls: int,
                      overlap: float = 0.5) -> float | None:
    """Return the AP of class ``cls`` over the images (``found[i]`` and ``truth[i]`` per image), or
    None when no image holds the class. Each true box matches at most one detection, best score first."""
    n_true = sum(1 for objs in truth for c, _ in objs if c == cls)
    if n_true == 0:
        return None
    dets = sorted(((s, i, b) for i, fs in enumerate(found) for c, s, b in fs if c == cls), key=lambda d: -d[0])
    used: set[tuple[int, int]] = set()
    tp = np.zeros(len(dets))
    for k, (_, i, b) in enumerate(dets):
        best, at = overlap, -1
        for j, (c, t) in enumerate(truth[i]):
            if c == cls and (i, j) not in used:
                v = iou(b, t)
                if v >= best:
                    best, at = v, j
        if at >= 0:
            used.add((i, at))
            tp[k] = 1
    if not len(dets):
        return 0.0
    hits = np.cumsum(tp)
    recall = hits / n_true
    precision = hits / np.arange(1, len(dets) + 1)
    # All-point interpolation: precision made monotone from the right, summed over recall steps.
    envelope = np.maximum.accumulate(precision[::-1])[::-1]
    steps = np.diff(np.concatenate([[0.0], recall]))
    return float((envelope * steps).sum())


def mean_ap(found: Sequence[Sequence[Found]], truth: Sequence[Sequence[Truth]], classes: int) -> float:
    """Return the mean of the classes' APs at IoU 0.5 (classes no image holds left out; 0 if none)."""
    aps = [a for c in range(classes) if (a := average_precision(found, truth, c)) is not None]
    return float(np.mean(aps)) if aps else 0.0
