"""An instruction image prepared for template matching: the maps every part type's search reads, made once
per image and shared by all types (:mod:`atsg.detect.search`, :mod:`atsg.detect.oriented`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .chamfer import BINS, Floats, Mask, closeness_of, direction_bins, distance, ink_of, pool
from .config import REFERENCE_DPI, DetectorConfig
from .marks import line_art

Index = npt.NDArray[np.intp]


@dataclass(frozen=True, slots=True, eq=False)
class DrawnPixels:
    """The drawn pixels of an image in reading order (row by row), each with the direction bin nearest to its
    line; ``rows[r]`` is the index of the first pixel on row ``r`` or below."""

    ys: Index
    xs: Index
    bins: Index
    rows: Index

    def within(self, x: int, y: int, w: int, h: int) -> tuple[Index, Index, Index]:
        """Return the rows, columns and bins of the drawn pixels in the ``w`` by ``h`` window at (x, y)."""
        a, b = int(self.rows[y]), int(self.rows[min(y + h, len(self.rows) - 1)])
        xs = self.xs[a:b]
        keep = (xs >= x) & (xs < x + w)
        return self.ys[a:b][keep], xs[keep], self.bins[a:b][keep]


class Scene:
    """An instruction image at ``dpi`` prepared for matching: drawn pixels (without marks: step numbers,
    dashes; see :mod:`atsg.detect.marks`), closeness maps per pooling level, and
    the drawn pixels split by line direction for the oriented rescoring."""

    def __init__(self, grey: npt.NDArray[np.uint8], config: DetectorConfig, dpi: float = REFERENCE_DPI) -> None:
        self.ink = line_art(ink_of(grey, config.chamfer.ink), config.marks, dpi)
        self.inkf = self.ink.astype(np.float32)
        self.config = config
        self.dpi = dpi
        self.levels: dict[tuple[int, float], Floats] = {}
        self._distance: dict[int, Floats | None] = {}  # per pooling factor: tolerances share one transform
        self._bin_distance: tuple[Floats | None, ...] | None = None
        self._oriented: dict[float, tuple[Floats, tuple[Floats, ...]]] = {}
        self._bins: tuple[tuple[Mask, ...], tuple[Mask, ...]] | None = None
        self._drawn: DrawnPixels | None = None

    def near(self, f: int, tolerance: float) -> Floats:
        """Return the closeness map pooled by ``f`` for a ``tolerance`` in full-resolution pixels."""
        key = (f, tolerance)
        if key not in self.levels:
            pooled = pool(self.ink, f)
            if f not in self._distance:
                self._distance[f] = distance(pooled)
            self.levels[key] = closeness_of(self._distance[f], pooled.shape, max(1.0, tolerance / f))
        return self.levels[key]

    def oriented(self, tolerance: float) -> tuple[Floats, tuple[Floats, ...]]:
        """Return, per direction bin, the closeness to lines of about that direction (within 45
        degrees; one ``(BINS, h, w)`` array, so that a pose's line pixels gather all bins at once) and the
        drawn pixels whose direction is nearest to that bin."""
        if tolerance not in self._oriented:
            if self._bins is None:
                self._bins = direction_bins(self.ink, self.config.chamfer)
            loose, strict = self._bins
            if self._bin_distance is None:
                self._bin_distance = tuple(distance(m) for m in loose)
            near = np.stack([closeness_of(d, self.ink.shape, tolerance) for d in self._bin_distance])
            # The drawn pixels by bin do not depend on the tolerance: one copy serves them all.
            drawn = next(iter(self._oriented.values()))[1] if self._oriented else tuple(m.astype(np.float32)
                                                                                        for m in strict)
            self._oriented[tolerance] = (near, drawn)
        return self._oriented[tolerance]

    def drawn(self) -> DrawnPixels:
        """Return the drawn pixels with their nearest direction bins (the strict split of :meth:`oriented`)."""
        if self._drawn is None:
            if self._bins is None:
                self._bins = direction_bins(self.ink, self.config.chamfer)
            _, strict = self._bins
            bins = np.zeros(self.ink.shape, np.intp)
            for k in range(1, BINS):
                bins[strict[k]] = k
            ys, xs = np.nonzero(self.ink)
            rows = np.searchsorted(ys, np.arange(self.ink.shape[0] + 1)).astype(np.intp)
            self._drawn = DrawnPixels(ys.astype(np.intp), xs.astype(np.intp), bins[ys, xs], rows)
        return self._drawn
