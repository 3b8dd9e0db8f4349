"""Non-maximum suppression and the reading order of detections, shared by the detectors."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from ..model import Box, Detection

Floats = npt.NDArray[np.float32]


def iou(a: Box, b: Box) -> float:
    """Return the intersection over union of two ``[x1, y1, x2, y2]`` boxes (0 when either is empty)."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    if w <= 0 or h <= 0:
        return 0.0
    inter = w * h
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def nms(boxes: Floats, scores: Floats, threshold: float, limit: int | None = None) -> list[int]:
    """Return the indices kept by greedy NMS, best score first: a box is dropped when it overlaps a kept
    one by more than ``threshold`` IoU. ``boxes`` is ``(n, 4)`` as ``x1, y1, x2, y2``. With ``limit``,
    only the first ``limit`` kept (the same as the first ``limit`` of all kept: greedy goes best first)."""
    if len(boxes) == 0:
        return []
    x1, y1, x2, y2 = (boxes[:, i].astype(np.float64) for i in range(4))
    area = np.maximum(x2 - x1, 0) * np.maximum(y2 - y1, 0)
    order = np.argsort(-scores, kind="stable")
    keep: list[int] = []
    while order.size and (limit is None or len(keep) < limit):
        i = int(order[0])
        keep.append(i)
        rest = order[1:]
        w = np.maximum(0.0, np.minimum(x2[i], x2[rest]) - np.maximum(x1[i], x1[rest]))
        h = np.maximum(0.0, np.minimum(y2[i], y2[rest]) - np.maximum(y1[i], y1[rest]))
        inter = w * h
        union = area[i] + area[rest] - inter
        overlap = np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)
        order = rest[overlap <= threshold]
    return keep


def nms_by_class(boxes: Floats, scores: Floats, classes: Sequence[int], threshold: float) -> list[int]:
    """Return the indices kept by NMS run separately for each class, best score first."""
    cls = np.asarray(classes)
    keep: list[int] = []
    for c in np.unique(cls):
        idx = np.flatnonzero(cls == c)
        keep.extend(int(idx[k]) for k in nms(boxes[idx], scores[idx], threshold))
    return sorted(keep, key=lambda i: -float(scores[i]))


def reading_order(detections: Iterable[Detection]) -> tuple[Detection, ...]:
    """Return ``detections`` top to bottom, then left to right, by box centre (boxless ones last, in order).

    The method reads an image's detections in their given order (ties between inputs go to the
    earlier one), so a detector's order must be stable and mean something: here, the reading order.
    """
    dets = list(detections)

    def key(i: int) -> tuple[int, float, float, int]:
        b = dets[i].box
        if b is None:
            return (1, 0.0, 0.0, i)
        return (0, round((b[1] + b[3]) / 2.0, 1), round((b[0] + b[2]) / 2.0, 1), i)

    return tuple(dets[i] for i in sorted(range(len(dets)), key=key))
