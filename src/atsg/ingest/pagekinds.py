"""Telling the parts list from the assembly steps, when nobody said which is which.

The parts list (and a hardware page) shows every part type once, at the start of the manual; a step
shows the few parts it joins. So, unless the manifest or the user says otherwise, the *leading*
pages on which at least 75% of the catalog's types (and at least three) are detected, about once
each (at most 1.5 detections per type shown), are parts lists; so are the leading pages on which
as many of the catalog's types have a template that appears there as it is (the page they were cut
from, :mod:`.cutfrom`: it tells the parts list where the detector sees too little there, or too
much). Every image from the first other page on is a step. The gutter split may have cut a
parts-list page into one piece per part; such a page is put back together as one image.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from itertools import groupby

import numpy as np

from ..catalog import Catalog
from ..errors import InputError
from ..model import Detection, ImageKind
from .cutfrom import Cut, shown_as_cut
from .model import PARTS, STEP, InstructionImage

SHARE = 0.75  # of the catalog's types shown
ONCE = 1.5  # detections per type shown, at most: a parts list shows each type about once
Found = tuple[Detection, ...]


def _enough(catalog: Catalog) -> int:
    """Return how many of the catalog's types a parts list shows at least."""
    return max(3, math.ceil(SHARE * len(catalog.parts)))


def looks_like_parts_list(detections: Sequence[Detection], catalog: Catalog) -> bool:
    """Return whether detections cover enough of the catalog's types to be its parts list."""
    if len(catalog.parts) < 3 or not detections:
        return False
    distinct = len({d.label for d in detections})
    # Most types once: a step that shows several types shows some of them several times (4 wheels).
    return distinct >= _enough(catalog) and len(detections) <= ONCE * distinct


def cut_from(images: Sequence[InstructionImage], catalog: Catalog, cuts: Sequence[Cut]) -> bool:
    """Return whether enough of the catalog's types have a template that appears as it is in ``images``
    (the pieces of one page) to make it the parts list the templates were cut from."""
    if len(catalog.parts) < 3 or not cuts:
        return False
    need = _enough(catalog)
    return len(shown_as_cut([(im.pixels, im.dpi) for im in images], cuts, need)) >= need


def _shift(d: Detection, dx: float, dy: float) -> Detection:
    if d.box is None:
        return d
    return Detection(d.label, d.score, (d.box[0] + dx, d.box[1] + dy, d.box[2] + dx, d.box[3] + dy))


def join_images(images: Sequence[InstructionImage], found: Sequence[Found]) -> tuple[InstructionImage, Found]:
    """Return one image covering the regions of ``images`` (all of one page) and their detections in it."""
    first = images[0]
    if len(images) == 1:
        return replace(first, kind=PARTS), found[0]
    x1 = min(im.region[0] for im in images)
    y1 = min(im.region[1] for im in images)
    x2 = max(im.region[2] for im in images)
    y2 = max(im.region[3] for im in images)
    canvas = np.full((y2 - y1, x2 - x1, 3), 255, np.uint8)
    dets: list[Detection] = []
    for im, f in zip(images, found, strict=True):
        ox, oy = im.region[0] - x1, im.region[1] - y1
        w, h = im.size
        canvas[oy:oy + h, ox:ox + w] = np.minimum(canvas[oy:oy + h, ox:ox + w], im.pixels)
        dets.extend(_shift(d, ox, oy) for d in f)
    name = first.page_name or first.name
    return InstructionImage.of(name, first.page, (x1, y1, x2, y2), canvas, PARTS, first.page_name,
                            first.page_size, first.dpi), tuple(dets)


def classify(images: Sequence[InstructionImage], found: Sequence[Found], catalog: Catalog, *, auto: bool = True,
             parts_pages: frozenset[int] = frozenset(),
             cuts: Sequence[Cut] = ()) -> tuple[list[InstructionImage], list[Found], list[ImageKind]]:
    """Return the images (a parts-list page joined into one), their detections, and each image's kind.

    A kind set on the image (by a manifest) is kept; pages in ``parts_pages`` are parts lists; with
    ``auto``, so are the leading pages whose detections look like a parts list, or on which enough
    of the templates ``cuts`` appear as they are; the rest are steps.
    """
    out_images: list[InstructionImage] = []
    out_found: list[Found] = []
    kinds: list[ImageKind] = []
    leading = True
    indexed = list(enumerate(images))
    for page, group in groupby(indexed, key=lambda pair: pair[1].page):
        members = list(group)
        ims = [im for _, im in members]
        fs = [found[i] for i, _ in members]
        given = [im.kind for im in ims]
        if any(k is not None for k in given):
            for im, f, k in zip(ims, fs, given, strict=True):
                out_images.append(im)
                out_found.append(f)
                kinds.append(k or STEP)
            leading = leading and all(k == PARTS for k in given)
            continue
        union = [d for f in fs for d in f]
        is_parts = page in parts_pages or (auto and leading and len(images) > len(ims)
                                            and (looks_like_parts_list(union, catalog)
                                                 or cut_from(ims, catalog, cuts)))
        if is_parts:
            im, f = join_images(ims, fs)
            out_images.append(im)
            out_found.append(f)
            kinds.append(PARTS)
        else:
            leading = False
            out_images.extend(ims)
            out_found.extend(fs)
            kinds.extend(STEP for _ in ims)
    return out_images, out_found, kinds


def parse_parts_pages(value: str) -> tuple[bool, frozenset[int]]:
    """Return (detect automatically?, page numbers) for ``--parts-pages`` = auto | none | 1,2,..."""
    v = value.strip().lower()
    if v == "auto":
        return True, frozenset()
    if v == "none":
        return False, frozenset()
    try:
        pages = frozenset(int(x) for x in v.split(",") if x.strip())
    except ValueError:
        raise InputError(f"--parts-pages: {value!r} is not 'auto', 'none' or page numbers like 1,2") from None
    if not pages or min(pages) < 1:
        raise InputError(f"--parts-pages: {value!r} needs page numbers from 1")
    return False, pages
