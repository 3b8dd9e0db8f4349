"""Bold, compact blobs of ink: how a printed step number is told from line art.

Line art draws parts with thin lines; a bold digit is a compact blob, most of whose pixels lie in strokes
wider than twice a radius (a morphological opening keeps exactly those), spanning only a few of its own
strokes across. Both the splitter (:mod:`.split`: which pieces start with a step number) and the
template detector (:mod:`atsg.detect.marks`: which ink to ignore) ask this of connected components.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

Ink = npt.NDArray[np.uint8]  # 1 where ink, 0 elsewhere
Labels = Any  # cv2.connectedComponentsWithStats's label image and stats (int32 arrays, typed as cv2 Mats)
Stats = Any


def bold_share(ink: Ink, labels: Labels, stats: Stats, radius: int) -> npt.NDArray[np.float64]:
    """Return, per connected component of ``ink`` (``labels`` and ``stats`` from
    ``cv2.connectedComponentsWithStats``), the share of its pixels in strokes wider than ``2 * radius``."""
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    bold = cv2.morphologyEx(ink, cv2.MORPH_OPEN, kernel) > 0
    area = np.maximum(stats[:, cv2.CC_STAT_AREA], 1)
    return np.asarray(np.bincount(labels[bold], minlength=len(stats)) / area, dtype=np.float64)


def compact(ink: Ink, labels: Labels, stats: Stats, chosen: npt.NDArray[np.bool_],
            extent: float) -> npt.NDArray[np.bool_]:
    """Return ``chosen`` less the components that span more than ``extent`` times their thickest stroke
    (a part drawn with lines made thick by enlarging spans many times its stroke; a digit a few)."""
    out = chosen.copy()
    if out.any():
        dist = cv2.distanceTransform(ink, cv2.DIST_L2, 3)
        for i in np.flatnonzero(out):
            x, y, bw, bh = (int(v) for v in stats[i, :4])
            depth = float(dist[y:y + bh, x:x + bw][labels[y:y + bh, x:x + bw] == i].max())
            out[i] = max(bw, bh) <= extent * 2 * depth
    return out
