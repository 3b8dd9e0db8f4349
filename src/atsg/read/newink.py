"""The ink a step adds to the assembly the step before drew: where new parts are drawn joined to it.

A step draws its new parts where they go, touching the assembly (Lack: three legs stand on the top,
the shelf leans inside the frame), so they are no drawing apart. Manuals mostly keep the view from one
step to the next; then the previous step's assembly, shifted and scaled (0.7-1.4x) to where it fits
this step's ink best, covers what this step takes over from it, and what it leaves uncovered (with
:data:`TOLERANCE_MM` of slack) is what the step adds. The fit is searched at a quarter of the
resolution, with the previous ink's share that lands on this step's ink as its score; below
:data:`MIN_COVER` the view has changed (the assembly was turned) and nothing is said.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

Ink = npt.NDArray[np.uint8]  # 1 where ink, 0 elsewhere

MIN_COVER = 0.5
TOLERANCE_MM = 1.5
SCALES = tuple(float(s) for s in np.geomspace(0.7, 1.4, 13))
_SHRINK = 0.25


def fit(previous: Ink, current: Ink) -> tuple[float, float, tuple[int, int]]:
    """Return how well ``previous`` fits into ``current`` at best (the share of its ink that lands on
    ink), the scale and the top-left corner (in ``current``'s pixels) of that fit."""
    small = cv2.resize(current.astype(np.uint8), None, fx=_SHRINK, fy=_SHRINK, interpolation=cv2.INTER_AREA)
    small = cv2.dilate((small > 0).astype(np.uint8), np.ones((3, 3), np.uint8)).astype(np.float32)
    best = (0.0, 1.0, (0, 0))
    for s in SCALES:
        shrunk = cv2.resize(previous.astype(np.uint8), None, fx=_SHRINK * s, fy=_SHRINK * s,
                            interpolation=cv2.INTER_AREA)
        tpl = (shrunk > 0).astype(np.float32)
        total = float(tpl.sum())
        if tpl.shape[0] > small.shape[0] or tpl.shape[1] > small.shape[1] or total == 0:
            continue
        _, top, _, at = cv2.minMaxLoc(cv2.matchTemplate(small, tpl, cv2.TM_CCORR))
        if top / total > best[0]:
            best = (float(top / total), s, (round(at[0] / _SHRINK), round(at[1] / _SHRINK)))
    return best


@dataclass(frozen=True, slots=True, eq=False)
class Added:
    """What a step adds (``ink``), where the fitted previous assembly lies (``covered``, its ink grown
    by the slack) and its box (x1, y1, x2, y2) in the step's pixels."""

    ink: Ink
    covered: Ink
    box: tuple[float, float, float, float]


def added(previous: Ink, current: Ink, dpi: float,
          fitted: tuple[float, float, tuple[int, int]] | None = None) -> Added | None:
    """Return ``current``'s ink that the previous step's assembly ``previous`` does not cover once fitted
    (see the module; ``fitted``: :func:`fit`'s answer, if known), or None where it does not fit (the
    view changed)."""
    cover, scale, (x, y) = fitted or fit(previous, current)
    if cover < MIN_COVER:
        return None
    scaled = cv2.resize(previous.astype(np.uint8), None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    placed = np.zeros_like(current, dtype=np.uint8)
    h, w = min(scaled.shape[0], current.shape[0] - y), min(scaled.shape[1], current.shape[1] - x)
    placed[y:y + h, x:x + w] = scaled[:h, :w]
    r = max(1, round(TOLERANCE_MM * dpi / 25.4))
    placed = np.asarray(cv2.dilate(placed, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))),
                        np.uint8)
    new = np.asarray((current > 0) & (placed == 0), np.uint8)
    return Added(new, np.asarray(placed > 0, np.uint8), (float(x), float(y), float(x + w), float(y + h)))
