"""What a manual draws that is not a part's outline, found so that matching can ignore it.

Two kinds of marks sit on or beside the parts in every instruction image and cost the chamfer score
(:mod:`atsg.detect.chamfer`) dearly: a mark inside a part's silhouette is ink the part's template does not
explain (lower precision), and a mark alone looks like a small part (a bold step number "1" fits a screw's
template; a "4" fits a caster's).

- **The step number**: a manual prints it bold in the top left corner of the step. Line art draws parts
  with thin lines; the number is a compact connected blob (a few of its own strokes across) most of
  whose pixels lie in strokes wider than 0.7 mm, 5 pixels at 150 dpi (a morphological opening keeps
  exactly those), lying in the corner. Elsewhere such a blob is kept: small hardware (a screw 2 mm wide) is drawn just
  as bold, and cannot be told from a digit by its shape.
- **Dashes**: a fastener's dashed insertion path is a row of short thin strokes. A short, thin,
  elongated blob with another one close by is a dash; a lone short stroke is kept (it may be the end of
  a part's line cut by an occluder).

Sizes are millimetres on the page (:class:`~atsg.detect.config.MarksConfig`), in pixels at the image's dpi.
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

from ..ingest.blobs import bold_share, compact
from .config import MarksConfig, ipx

Mask = npt.NDArray[np.bool_]


def marks(ink: Mask, config: MarksConfig, dpi: float) -> Mask:
    """Return the drawn pixels of ``ink`` (at ``dpi``) that belong to the step number or to dashes (see the module)."""
    u = ink.astype(np.uint8)
    n, labels, stats, centres = cv2.connectedComponentsWithStats(u, connectivity=8)
    if n <= 1:
        return np.zeros(ink.shape, np.bool_)
    radius = ipx(config.solid_radius_mm, dpi)
    dash = ipx(config.dash_mm, dpi)
    share = bold_share(u, labels, stats, radius)
    # Bold *and* compact: a digit or a dot is a few strokes across, while a part drawn with lines
    # made thick by enlarging (a template pasted bigger) spans many times its stroke.
    height, width = ink.shape
    in_corner = ((stats[:, cv2.CC_STAT_LEFT] + stats[:, cv2.CC_STAT_WIDTH] <= config.step_corner * width)
                 & (stats[:, cv2.CC_STAT_TOP] + stats[:, cv2.CC_STAT_HEIGHT] <= config.step_corner * height))
    drop = (share >= config.solid_share) & in_corner
    drop[0] = False
    drop = compact(u, labels, stats, drop, config.solid_extent)
    widths, heights = stats[:, cv2.CC_STAT_WIDTH], stats[:, cv2.CC_STAT_HEIGHT]
    long_side, short_side = np.maximum(widths, heights), np.minimum(widths, heights)
    stroke = (long_side <= dash) & (long_side >= config.dash_aspect * short_side) & (share == 0)
    stroke[0] = False
    idx = np.flatnonzero(stroke)
    if idx.size > 1:
        c = centres[idx]
        # Pairwise distances between the short strokes only: a few hundred at most per image.
        d = np.hypot(c[:, None, 0] - c[None, :, 0], c[:, None, 1] - c[None, :, 1])
        np.fill_diagonal(d, np.inf)
        drop[idx[(d < config.dash_gap * dash).any(axis=1)]] = True
    drop[0] = False
    return np.asarray(drop[labels], dtype=np.bool_)


def line_art(ink: Mask, config: MarksConfig, dpi: float) -> Mask:
    """Return ``ink`` without its marks: the parts' outlines that templates are matched against."""
    return np.asarray(ink & ~marks(ink, config, dpi), dtype=np.bool_)
