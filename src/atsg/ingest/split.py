"""Splitting a page into its instruction images by the white gutters between them (recursive XY cut).

A manual lays its steps out in rows and columns separated by white space. The row profile of a page
(ink pixels per row) is zero across a horizontal gutter, the column profile across a vertical one;
cutting at every white run at least ``gutter`` pixels wide, first one way and then, inside each
piece, the other, recovers the layout. Depth is limited (rows, then columns, by default) so that the
white space *inside* one step, between its parts, is not mistaken for a gutter. Pieces too small to
be a step (a step number, a side drawing of the screws: tiny, or under a fifth of the
largest piece) are merged into the nearest piece; specks far from everything (a page number) are dropped.
Where some pieces of a page start with a printed step number (bold, in the top left corner), a piece
without one is part of a step that a gutter-wide gap cut in two, and joins its nearest piece.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from ..errors import ManualError
from .blobs import bold_share, compact
from .model import InstructionImage, Page, Pixels, Region, grey

Mask = npt.NDArray[np.bool_]


@dataclass(frozen=True, slots=True)
class SplitOptions:
    """``gutter``: the narrowest white run between two steps; ``min_size``: the smallest step (pixels).
    ``depth``: how many levels of cuts (rows, then columns, ...); ``ink``: grey level below which a
    pixel is drawn; ``margin``: white border kept around each image."""

    gutter: int
    min_size: int
    margin: int
    depth: int = 2
    ink: int = 200
    number: int = 22  # the least height of a printed step number
    bold: int = 2  # a stroke at least twice this wide is bold (a step number's; line art's are thinner)
    corner: int = 75  # a step number starts this close to its step's top left corner, or closer

    @staticmethod
    def for_dpi(dpi: float, gutter_inches: float = 0.3) -> SplitOptions:
        """Return the options for pages rendered at ``dpi``: a gutter of ``gutter_inches``, steps of at
        least 0.6 inch, a margin of 0.05 inch, step numbers at least 0.15 inch tall, starting within half an
        inch (or an eighth of the step) of its top left corner."""
        return SplitOptions(gutter=max(2, round(gutter_inches * dpi)), min_size=max(8, round(0.6 * dpi)),
                            margin=max(1, round(0.05 * dpi)), number=max(6, round(0.15 * dpi)),
                            bold=max(1, round(0.34 / 25.4 * dpi)), corner=max(4, round(0.5 * dpi)))


def ink_mask(pixels: Pixels, level: int = 200) -> Mask:
    """Return where the page is drawn, without isolated specks (scanner dust) of one or two pixels."""
    mask = grey(pixels) < level
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n > 1:
        small = stats[:, cv2.CC_STAT_AREA] <= 2
        small[0] = False
        if small.any():
            mask = mask & ~small[labels]
    return np.asarray(mask, dtype=np.bool_)


def _bands(profile: npt.NDArray[np.int64], gutter: int) -> list[tuple[int, int]]:
    """Return the inked runs of ``profile`` as ``[start, end)`` pairs, merging runs closer than ``gutter``."""
    idx = np.flatnonzero(profile > 0)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > gutter)
    starts = np.concatenate(([idx[0]], idx[breaks + 1]))
    ends = np.concatenate((idx[breaks], [idx[-1]])) + 1
    return [(int(s), int(e)) for s, e in zip(starts, ends, strict=True)]


def _tight(mask: Mask, box: Region) -> Region | None:
    x1, y1, x2, y2 = box
    sub = mask[y1:y2, x1:x2]
    rows, cols = np.flatnonzero(sub.any(axis=1)), np.flatnonzero(sub.any(axis=0))
    if rows.size == 0:
        return None
    return (x1 + int(cols[0]), y1 + int(rows[0]), x1 + int(cols[-1]) + 1, y1 + int(rows[-1]) + 1)


def _xy_cut(mask: Mask, box: Region, depth: int, rows_first: bool, gutter: int) -> list[Region]:
    tight = _tight(mask, box)
    if tight is None:
        return []
    x1, y1, x2, y2 = tight
    if depth > 0:
        for along_rows in (rows_first, not rows_first):
            sub = mask[y1:y2, x1:x2]
            profile = sub.sum(axis=1 if along_rows else 0)
            bands = _bands(profile, gutter)
            if len(bands) > 1:
                out: list[Region] = []
                for s, e in bands:
                    child = (x1, y1 + s, x2, y1 + e) if along_rows else (x1 + s, y1, x1 + e, y2)
                    out.extend(_xy_cut(mask, child, depth - 1, not along_rows, gutter))
                return out
    return [tight]


def _gap(a: Region, b: Region) -> int:
    dx = max(0, max(a[0], b[0]) - min(a[2], b[2]))
    dy = max(0, max(a[1], b[1]) - min(a[3], b[3]))
    return max(dx, dy)


def _union(a: Region, b: Region) -> Region:
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


MINOR = 0.2  # a piece under this share of the largest piece's area is part of a step, not a step


def _area(r: Region) -> int:
    return (r[2] - r[0]) * (r[3] - r[1])


def _tiny(r: Region, options: SplitOptions) -> bool:
    rw, rh = r[2] - r[0], r[3] - r[1]
    return max(rw, rh) < options.min_size or min(rw, rh) < options.min_size // 3


def _speck_home(out: list[Region], i: int, options: SplitOptions) -> int | None:
    """Return where a speck (a number) belongs: the piece it stands above or beside (a step number
    sits at the top left of its step, however far to the left), or the piece right above it (a
    caption); None when it belongs nowhere (a page number in the bottom margin)."""
    r = out[i]
    best: tuple[int, int] | None = None
    for k, p in enumerate(out):
        if k == i:
            continue
        if r[1] >= p[3]:  # below the piece: only a caption close under it
            cost = r[1] - p[3]
            if cost > options.gutter:
                continue
        else:
            cost = max(0, p[1] - r[3])
            if cost > 3 * options.gutter:
                continue
        key = (cost, _gap(p, r))
        if best is None or key < (best[0], _gap(out[best[1]], r)):
            best = (cost, k)
    return None if best is None else best[1]


def merge_pieces(pieces: list[Region], options: SplitOptions) -> list[Region]:
    """Return the steps among the cut ``pieces``: each piece too small to be a step (a side drawing
    of the screws, a fifth of the largest piece or less) is merged into the nearest other piece; a
    speck (a number, under half the smallest step) joins the piece it labels or is dropped. The order
    of the surviving pieces is kept."""
    out = list(pieces)
    while len(out) > 1:
        largest = max(_area(r) for r in out)
        weak = [i for i, r in enumerate(out) if _tiny(r, options) or _area(r) < MINOR * largest]
        if not weak:
            break
        i = min(weak, key=lambda k: _area(out[k]))
        r = out[i]
        if max(r[2] - r[0], r[3] - r[1]) < options.min_size // 2:
            home = _speck_home(out, i, options)
        else:
            home = min((k for k in range(len(out)) if k != i), key=lambda k: _gap(out[k], r))
        if home is not None:
            out[home] = _union(out[home], r)
        del out[i]
    return out


NUMBER_CORNER = 0.12  # ... or within this share of its step's width from its left
NUMBER_HIGH = 0.5  # ... and in its upper half (a part drawn above it may start the step higher)
SOLID = 0.6  # ... most of its pixels in bold strokes
COMPACT = 6.0  # ... and it spans at most this many times its thickest stroke


def has_number(mask: Mask, box: Region, options: SplitOptions) -> bool:
    """Return whether the piece ``box`` of ``mask`` starts with a printed step number: a bold, compact blob
    at least ``options.number`` tall in its top left corner, where a manual prints the number of a step."""
    x1, y1, x2, y2 = box
    u = mask[y1:y2, x1:x2].astype(np.uint8)
    _, labels, stats, _ = cv2.connectedComponentsWithStats(u, connectivity=8)
    w, h = x2 - x1, y2 - y1
    corner = ((stats[:, cv2.CC_STAT_LEFT] <= max(NUMBER_CORNER * w, options.corner))
              & (stats[:, cv2.CC_STAT_TOP] <= max(NUMBER_HIGH * h, options.corner))
              & (stats[:, cv2.CC_STAT_HEIGHT] >= options.number))
    corner[0] = False
    if not corner.any():
        return False
    share = bold_share(u, labels, stats, options.bold)
    return bool(compact(u, labels, stats, corner & (share >= SOLID), COMPACT).any())


def numbered(mask: Mask, steps: list[Region], options: SplitOptions) -> list[Region]:
    """Return ``steps`` with each piece that starts with no step number merged into the nearest piece, when
    another piece of the page starts with one: a gutter-wide gap inside a step (a part drawn above the
    assembly it goes into) cut it in two, and only one half holds its number. A page that prints no
    step numbers keeps its pieces."""
    out = list(steps)
    marked = [has_number(mask, r, options) for r in out]
    if not any(marked):
        return out
    while len(out) > 1 and not all(marked):
        i = marked.index(False)
        home = min((k for k in range(len(out)) if k != i), key=lambda k: _gap(out[k], out[i]))
        out[home] = _union(out[home], out[i])
        del out[i], marked[i]
    return out


def split_regions(pixels: Pixels, options: SplitOptions) -> tuple[Region, ...]:
    """Return the instruction-image regions of one page, in reading order (rows, then left to right).

    Raises :class:`ManualError` (without a file name: the caller adds it) when the page is blank.
    """
    mask = ink_mask(pixels, options.ink)
    h, w = mask.shape
    pieces = _xy_cut(mask, (0, 0, w, h), options.depth, True, options.gutter)
    if not pieces:
        raise ManualError("the page has no content (it is blank)")
    steps = numbered(mask, merge_pieces(pieces, options), options)
    m = options.margin
    return tuple((max(0, x1 - m), max(0, y1 - m), min(w, x2 + m), min(h, y2 + m)) for x1, y1, x2, y2 in steps)


def cut_pages(pages: Iterable[Page], options: SplitOptions) -> Iterator[InstructionImage]:
    """Yield the instruction images of ``pages``: the manifest's regions where given, the whole page
    where ``split`` is off, else the regions found by :func:`split_regions`. An image is named after
    its page, with ``-k`` appended when the page holds several."""
    for page in pages:
        h, w = page.pixels.shape[:2]
        if page.regions is not None:
            specs = [(s.box, s.kind or page.kind, s.name) for s in page.regions]
        elif not page.split:
            if not ink_mask(page.pixels, options.ink).any():
                raise ManualError(f"page {page.number} has no content (it is blank)", page.source)
            specs = [((0, 0, w, h), page.kind, None)]
        else:
            try:
                regions = split_regions(page.pixels, options)
            except ManualError as exc:
                raise ManualError(f"page {page.number} has no content (it is blank)", page.source) from exc
            specs = [(r, page.kind, None) for r in regions]
        for k, (box, kind, name) in enumerate(specs):
            x1, y1, x2, y2 = box
            crop = np.ascontiguousarray(page.pixels[y1:y2, x1:x2])
            label = name or (page.name if len(specs) == 1 else f"{page.name}-{k + 1}")
            yield InstructionImage.of(label, page.number, box, crop, kind, page.name, (w, h), page.dpi)
