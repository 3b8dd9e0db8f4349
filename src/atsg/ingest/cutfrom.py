"""Which of the catalog's templates an image shows as they are: the parts list they were cut from.

A catalog's templates are most often cut from the manual's own parts list (``atsg catalog``, the
generated manuals), where each appears pixel for pixel, at its own scale. A step draws its parts
joined, turned and hidden behind each other, and matches at most a small fastener or two that
closely. So a leading page on which most types' templates appear as they are is the parts list, even
where a detector sees little there (a model trained on steps, which never saw a parts list) or sees
each type several times (the template detector's weak echoes of a type in other parts' lines, which
its "about once each" test counts against it). A catalog whose templates were drawn elsewhere
matches nowhere, and the detections decide alone (:mod:`.pagekinds`).

The test is normalised cross-correlation at the template's own scale, both sides at no more than
:data:`MATCH_DPI` (at half of it, the parts list's own drawings fall to 0.77-0.9, among a step's
best). It stops once enough types are found.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from ..catalog import Catalog
from ..errors import AtsgError
from .folder import image_dpi, read_image
from .model import Pixels, grey

MATCH_DPI = 150.0  # both sides are compared at this resolution, or their own if coarser
SAME = 0.85  # correlation at or above which a template appears as it is (generated manuals, seeds 101-103:
# the parts list's own drawings 0.88-0.99; in a step, all types but one small fastener below 0.77)
COARSE = 0.5  # the search for places runs at this share of MATCH_DPI
ROUGH = 0.5  # a place whose coarse correlation is below this is not looked at closer (the parts list's own: 0.77+)
PLACES = 3  # the best coarse places scored at the full resolution
DEFAULT_DPI = 150.0  # of a template file that states none (as the template detector reads it)
Grey = npt.NDArray[np.uint8]


@dataclass(frozen=True, slots=True)
class Cut:
    """One template image of type ``label``, grey, at ``dpi``."""

    label: str
    pixels: Grey
    dpi: float


def read_cuts(catalog: Catalog, root: Path) -> tuple[Cut, ...]:
    """Return the catalog's template images (paths relative to ``root``, the catalog's folder). One
    that cannot be read is left out: this is only a hint about page kinds, and a detector that needs
    the templates says what is wrong with them."""
    out: list[Cut] = []
    for part in catalog.parts:
        for rel in part.templates:
            path = root / rel
            try:
                pixels = read_image(path, root)
            except AtsgError:
                continue
            if pixels.size:
                out.append(Cut(part.name, grey(pixels), image_dpi(path) or DEFAULT_DPI))
    return tuple(out)


def _scaled(pixels: Grey, scale: float) -> Grey:
    if abs(scale - 1.0) < 1e-6:
        return pixels
    size = (max(1, round(pixels.shape[1] * scale)), max(1, round(pixels.shape[0] * scale)))
    return np.asarray(cv2.resize(pixels, size, interpolation=cv2.INTER_AREA), dtype=np.uint8)


def shown_as_cut(images: Sequence[tuple[Pixels, float]], cuts: Sequence[Cut], need: int = 0) -> frozenset[str]:
    """Return the types of which some template appears as it is (correlation at least :data:`SAME`, at
    the template's scale) in one of ``images`` (pixels and dpi: the pieces of one page). With ``need``,
    it stops once the answer to "at least ``need`` types?" is known: a step page costs a few matches."""
    scenes = [_Scene(grey(pixels), dpi) for pixels, dpi in images]
    labels = list(dict.fromkeys(c.label for c in cuts))
    found: set[str] = set()
    for i, label in enumerate(labels):
        if need and (len(found) >= need or len(found) + len(labels) - i < need):
            break
        if any(scene.shows(cut) for cut in cuts if cut.label == label for scene in scenes):
            found.add(label)
    return frozenset(found)


class _Scene:
    """One image, at :data:`MATCH_DPI` (or its own, if coarser) and at half of that for the search."""

    def __init__(self, pixels: Grey, dpi: float) -> None:
        self.at = min(dpi, MATCH_DPI)
        self.fine = _scaled(pixels, self.at / dpi)
        self.coarse = _scaled(self.fine, COARSE)

    def shows(self, cut: Cut) -> bool:
        """Return whether ``cut`` appears here as it is. The places are searched at half the resolution
        (a sixteenth of the work), and the few best of them scored at the full one."""
        t = _scaled(cut.pixels, self.at / cut.dpi)
        th, tw = t.shape
        if th > self.fine.shape[0] or tw > self.fine.shape[1] or t.min() == t.max():
            return False  # larger than the image, or blank: it cannot appear here
        small = _scaled(t, COARSE)
        if small.shape[0] > self.coarse.shape[0] or small.shape[1] > self.coarse.shape[1] or small.min() == small.max():
            return float(cv2.matchTemplate(self.fine, t, cv2.TM_CCOEFF_NORMED).max()) >= SAME
        rough = cv2.matchTemplate(self.coarse, small, cv2.TM_CCOEFF_NORMED)
        pad = round(2 / COARSE)  # the coarse grid's rounding, at the full resolution
        for _ in range(PLACES):
            _, best, _, (x, y) = cv2.minMaxLoc(rough)
            if best < ROUGH:
                return False
            fx, fy = round(x / COARSE), round(y / COARSE)
            x1, y1 = max(0, fx - pad), max(0, fy - pad)
            window = self.fine[y1:min(self.fine.shape[0], fy + th + pad), x1:min(self.fine.shape[1], fx + tw + pad)]
            if window.shape[0] >= th and window.shape[1] >= tw and \
                    float(cv2.matchTemplate(window, t, cv2.TM_CCOEFF_NORMED).max()) >= SAME:
                return True
            r = max(1, min(small.shape) // 2)  # the next place: away from this one
            rough[max(0, y - r):y + r + 1, max(0, x - r):x + r + 1] = -1.0
        return False
