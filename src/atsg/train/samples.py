"""Training images with exact labels, made here: steps rendered by ``atsg synth``'s machinery for a
product with a 3D description, or template crops pasted among clutter for one known only by its
catalog (:mod:`.paste`).

A :class:`Sample` is one grey instruction image and its labelled boxes. Labels follow the truth's
rule for what a detector should report (:func:`atsg.synth.truth.truth_manual`): the parts that show
enough, not an inserted fastener (only its head shows), not the repeat inside a detail box. Those
others stay unlabelled on purpose, so that the detector learns to leave them out.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..synth.manual import synthesize
from ..synth.product import Product

Box = tuple[float, float, float, float]
Grey = npt.NDArray[np.uint8]
# Wider view changes than a manual's own jitter: the detector should not learn one manual's views.
VIEW_SPREAD = 2.5


@dataclass(frozen=True, slots=True, eq=False)
class Sample:
    """One training image (grey, white paper) and its objects as (class index, box in its pixels)."""

    pixels: Grey
    objects: tuple[tuple[int, Box], ...]


def spread_views(product: Product, spread: float = VIEW_SPREAD) -> Product:
    """Return ``product`` with each step's random view change widened ``spread`` times."""
    steps = tuple(dataclasses.replace(s, jitter=(s.jitter[0] * spread, s.jitter[1] * spread))
                  for s in product.steps)
    return dataclasses.replace(product, steps=steps)


def synth_samples(product: Product, names: Sequence[str], seeds: Sequence[int], dpi: int = 150,
                  done: Callable[[], None] | None = None) -> list[Sample]:
    """Return the instruction images of ``product``'s manuals drawn with ``seeds`` (views widened by
    :func:`spread_views`), labelled with the classes ``names``; the parts-list page is left out.

    Raises :class:`InputError` when the product has a part type that ``names`` lacks."""
    index = {n: i for i, n in enumerate(names)}
    missing = [p for p in product.parts if p not in index]
    if missing:
        raise InputError(f"the product {product.name!r} has part type {missing[0]!r}, which the catalog lacks")
    wide = spread_views(product)
    out: list[Sample] = []
    for seed in seeds:
        manual = synthesize(wide, seed=seed, dpi=dpi)
        for placed in manual.images:
            if placed.kind != "step":
                continue
            x1, y1, x2, y2 = placed.region
            page = np.asarray(manual.pages[placed.page - 1].convert("L"))
            pixels = np.ascontiguousarray(page[y1:y2, x1:x2])
            objects = tuple((index[o.label], o.box) for o in placed.objects
                            if o.visible and not o.inset and o.box[2] > o.box[0] and o.box[3] > o.box[1])
            out.append(Sample(pixels, objects))
        if done is not None:
            done()
    return out
