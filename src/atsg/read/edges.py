"""Hardware found along a longer line is that line: a drawn edge, not a bolt; and no hardware is drawn
smaller than :data:`MIN_HARDWARE_MM`.

A screw or a hanger bolt shrunk to the size the steps draw it is little more than a line a few pixels
wide, and the template detector finds such a line along every long straight edge of a leg or a board
(Lack: five false bolts stacked along one leg's edge in a step). A real one ends: past its ends along
its length there is white, or another drawing across it (the hole it goes into, the board it stands on).
So an elongated detection (its long side at least :data:`ELONGATED` times its short one) is dropped
where ink goes on past **both** its ends, in line with it, for :data:`REACH` of its length: it lies
along a longer line. Past one end only is not enough: a screw is drawn with its screwdriver in line
(Agam: its hardware detections fell from 28 to 2), and so a stretch at a line's end (Lack: an
edge meeting a corner) is kept.

The steps draw hardware 3-10 times smaller than the inventory, and the detector looks for it down to 11
times smaller: at that end a screw is a 6 x 14 px blot at 150 dpi, which any hatch or hole matches.
The smallest hardware the three real manuals draw in their steps is about 2 mm long (Hemnes' short
screws; its dowels 3.4 mm): a detection whose long side is under :data:`MIN_HARDWARE_MM` is dropped.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence

import numpy as np
import numpy.typing as npt

from ..model import Detection
from .glyphs import INK, Grey

ELONGATED = 3.0
REACH = 0.35  # of the detection's length, looked at past each end
GOES_ON = 0.8  # share of that stretch's rows (or columns) with ink in the detection's width
MIN_HARDWARE_MM = 2.0


def _goes_on(ink: npt.NDArray[np.bool_], lo: int, hi: int, across: tuple[int, int], vertical: bool) -> bool:
    """Return whether ink fills the stretch [lo, hi) along the axis, within ``across``."""
    a, b = across
    if lo < 0 or hi > ink.shape[0 if vertical else 1] or b <= a:  # out of view: not seen to go on
        return False
    band = ink[lo:hi, a:b] if vertical else ink[a:b, lo:hi].T
    return bool(band.any(axis=1).mean() >= GOES_ON)


def along_lines(grey: Grey, found: Sequence[Detection], hardware: Collection[str],
                dpi: float) -> tuple[Detection, ...]:
    """Return ``found`` (boxes in ``grey``'s pixels, at ``dpi``) without the detections of the
    ``hardware`` types that lie along a longer line or are drawn too small (see the module)."""
    ink = grey < INK
    h, w = ink.shape
    least = MIN_HARDWARE_MM * dpi / 25.4
    kept = []
    for d in found:
        if d.box is None or d.label not in hardware:
            kept.append(d)
            continue
        x1, y1, x2, y2 = (round(v) for v in d.box)
        bw, bh = x2 - x1, y2 - y1
        if max(bw, bh) < least:
            continue
        vertical = bh >= bw
        long_side, short_side = (bh, bw) if vertical else (bw, bh)
        if long_side < ELONGATED * max(1, short_side):
            kept.append(d)
            continue
        reach = max(2, round(REACH * long_side))
        across = (max(0, x1), min(w, x2)) if vertical else (max(0, y1), min(h, y2))
        start, end = (y1, y2) if vertical else (x1, x2)
        if not (_goes_on(ink, start - reach, start, across, vertical) and
                _goes_on(ink, end, end + reach, across, vertical)):
            kept.append(d)
    return tuple(kept)
