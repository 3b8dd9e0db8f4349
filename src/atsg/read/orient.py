"""Pages turned by a quarter: a landscape page in a portrait manual (or the other way round) is read
both ways turned, and kept the way that reads more labels (counts, articles, bold numbers).

A page that was scanned or exported sideways shows its counts and step numbers sideways, and the
readers take labels upright only (a lone step number has no direction of its own). Only pages whose
aspect differs from most of the manual's are tried, so an upright manual costs nothing more.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .glyphs import Grey
from .ocr import Recognizer
from .words import read_words


def _landscape(g: Grey) -> bool:
    return bool(g.shape[1] > g.shape[0])


def quarter_turns(greys: Sequence[Grey], dpi: float, recognizer: Recognizer) -> list[int]:
    """Return, per page, how many quarter turns counter-clockwise (``np.rot90``'s k: 0, 1 or 3) make it
    upright."""
    wide = sum(_landscape(g) for g in greys)
    usual = wide * 2 > len(greys)
    out = []
    for g in greys:
        if _landscape(g) == usual:
            out.append(0)
            continue
        best = max((len(read_words(np.ascontiguousarray(np.rot90(g, k)), dpi, recognizer)), -abs(k - 2), k)
                   for k in (0, 1, 3))
        out.append(best[2])
    return out
