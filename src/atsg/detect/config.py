"""The template detector's settings: one frozen value per stage, each threshold named once with its reason.

Lengths on the page are millimetres (fields ending ``_mm``): :func:`px` turns them into pixels at the
resolution an image is matched at, which is the dpi the image was rendered at (carried on each
:class:`~atsg.ingest.model.InstructionImage`), or :attr:`TemplateConfig.match_dpi` for finer ones.
The defaults were tuned at 150 dpi, and each millimetre value gives back the pixel count it replaced
there (8 px = 1.35 mm). A few sizes belong to the raster, not the page (a kernel that finds local maxima,
the smallest pose that still has a shape): those are pixels (``_px``). Shares, ratios and scores have
no unit.

    template   TemplateConfig   thresholds per part type, calibration, caches, the resolution matched at
    chamfer    ChamferConfig    scales, poses, tolerances of the distance maps, what counts as drawn
    search     SearchConfig     the coarse search and the full-resolution rescoring
    explain    ExplainConfig    which overlapping matches are one part, which read other parts' lines
    marks      MarksConfig      the step number and the dashes left out of matching
    callouts   CalloutConfig    the framed detail boxes whose content is not reported
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

MM_PER_INCH = 25.4
REFERENCE_DPI = 150.0  # the resolution the defaults were tuned at, and ``atsg run``'s default


def px(mm: float, dpi: float) -> float:
    """Return ``mm`` millimetres on the page in pixels at ``dpi``."""
    return mm * dpi / MM_PER_INCH


def ipx(mm: float, dpi: float, least: int = 1) -> int:
    """Return ``mm`` millimetres in whole pixels at ``dpi``, at least ``least``."""
    return max(least, round(px(mm, dpi)))


def scale_ladder(lo: float, hi: float, step: float = 1.05) -> tuple[float, ...]:
    """Return scales from ``lo`` to ``hi`` in geometric steps of ``step``, always including 1.0."""
    if not 0 < lo <= 1.0 <= hi:
        raise ValueError("the scale range must hold 1.0")
    down = math.floor(math.log(1.0 / lo) / math.log(step) + 1e-9)
    up = math.floor(math.log(hi) / math.log(step) + 1e-9)
    return tuple(round(step**k, 6) for k in range(-down, up + 1))


POSES = tuple((a, m) for m in (False, True) for a in (0, 90, 180, 270))  # (degrees, mirrored)


@dataclass(frozen=True, slots=True)
class TemplateConfig:
    """Thresholds per part type and what the detector keeps between images (:mod:`.template`)."""

    threshold: float = 0.5  # a match is a part from this score (harmonic mean of coverage and precision)
    confusion_margin: float = 0.05  # a type is raised this far above its best fit on another type's template
    max_threshold: float = 0.75  # ... but no higher, so that a plain part (a board) stays detectable
    calibration_floor: float = 0.8  # share of the base threshold down to which templates are matched to each other
    calibration_pad: float = 0.25  # white around a template matched alone, as a share of its longer side
    pad_mm: float = 1.35  # white border added to an image, so that a part at its edge keeps its ring of white
    rescue: float = 0.85  # candidates this close to their threshold may reach it once others explain their clutter
    candidates: float = 1.0  # below 1, also hand over matches down to this share of the thresholds (decoding's),
    # explained away after the detector's own choice, which they leave as it is
    overlap: float = 0.5  # IoU above which two matches are one part, whatever their types
    callout_extra: int = 1  # an image shows at most a type's catalog count plus this many (a callout not recognised)
    match_dpi: float = REFERENCE_DPI  # finer images are resampled to this: line art keeps its shape, and cost
    # grows with the square of the dpi; coarser images are matched as they are, every size scaled to them
    template_dpi: float = REFERENCE_DPI  # the resolution of a template image that does not say its own
    keep_bytes: int = 8 * 2**20  # a pose larger than this is made again for each image, not kept
    budget_bytes: int = 384 * 2**20  # poses kept between images in all
    ship_bytes: int = 2**18  # full-resolution poses up to this size go to worker processes with the detector


@dataclass(frozen=True, slots=True)
class ChamferConfig:
    """How templates are posed and compared through distance maps (:mod:`.chamfer`)."""

    scales: tuple[float, ...] = field(default_factory=lambda: scale_ladder(0.5, 2.0))  # a step draws a part
    # at 0.5 to 2 times its size in the parts list, in steps of 5%
    poses: tuple[tuple[int, bool], ...] = POSES  # manuals turn parts by right angles and mirror them
    tolerance: float = 0.03  # distance at which a line no longer counts as matched, as a share of the
    # template's size (a view that differs a little moves the lines of a big part further)
    tolerances_mm: tuple[float, ...] = (0.254, 0.508, 1.016, 2.032)  # ... rounded down to one of these
    # (1.5 to 12 px at 150 dpi), so that a few image maps serve every template
    ink: int = 170  # grey level below which a pixel is drawn
    shrunk_ink: int = 220  # ... in a template shrunk below its size: its thin lines turn grey, still drawn
    ring: float = 0.12  # precision also looks this share of the pose's smaller side around its silhouette
    ring_max_mm: float = 1.0  # ... but no further (a big part's ring would reach its neighbours)
    caption_gap_mm: float = 0.34  # a mark this close to a template's drawing belongs to it, else it is a caption
    same_pose: float = 0.9  # two poses whose thickened drawings overlap this much (IoU) are one pose
    same_pose_px: int = 5  # ... thickened by a square of this side, which forgives anti-aliasing
    min_pose_px: int = 4  # a pose with a side below this has no shape left to match
    min_coarse_px: int = 10  # a pose keeps at least this many pixels across at its coarse level
    levels: tuple[int, ...] = (4, 2, 1)  # pooling factors of the coarse search, coarsest first
    blur_px: float = 1.0  # the drawing is blurred this much before its line directions are taken
    tensor_px: int = 5  # ... and the structure tensor averaged over a square of this side


@dataclass(frozen=True, slots=True)
class SearchConfig:
    """The coarse-to-fine search (:mod:`.search`)."""

    candidates: int = 40  # coarse candidates per part type rescored at full resolution
    coarse: float = 0.75  # share of the threshold a coarse candidate's coverage must reach
    coarse_overlap: float = 0.5  # coarse candidates overlapping more (IoU) are one candidate
    peak_px: int = 5  # a coverage peak is the highest in a square of this side (coarse pixels)
    slack_px: int = 2  # the full-resolution search looks this far (plus two coarse pixels) around a coarse peak
    plain: float = 0.8  # a candidate whose plain coverage stays below this share of the threshold is not rescored
    neighbours: float = 0.85  # from this share of the threshold the neighbouring scales are tried as well
    inside: float = 0.25  # with less drawn inside its silhouette than this share of its lines, a pose is not there


@dataclass(frozen=True, slots=True)
class ExplainConfig:
    """Which matches of one image are kept (:mod:`.explain`)."""

    nested: float = 0.8  # share of the smaller box inside the bigger one for two matches to be nested
    scale_gap: float = 1.3  # scale ratio from which two nested same-type matches are drawn by different cameras
    redundant: float = 0.3  # a match whose lines are more than this share explained already is no new part
    claim: float = 0.5  # a kept match claims the drawn pixels it explains at least this well (0..1)
    fastener_scale: float = 1.5  # a fastener drawn smaller than the image's scale by more than this factor is
    # a small template fitted to other lines (one camera draws a step: its true parts agree within ~1.3 in the
    # generated manuals; false fasteners sit at the ladder's 0.5 where the rest is drawn at 0.8-1.7; tuned on
    # seeds 20-29 of the bundled products, 1.25 and 2.0 worse)


@dataclass(frozen=True, slots=True)
class MarksConfig:
    """The step number and the dashes of insertion paths (:mod:`.marks`)."""

    solid_radius_mm: float = 0.34  # strokes wider than twice this are bold (line art's lines are 0.2-0.5 mm)
    solid_share: float = 0.6  # a blob is a solid mark when this share of its pixels lies in bold strokes
    solid_extent: float = 6.0  # ... and it spans at most this many times its thickest stroke
    step_corner: float = 0.2  # the step number lies within this share of the image's width and height, top left
    dash_mm: float = 2.4  # longest side of a dash's bounding box
    dash_aspect: float = 2.0  # a dash is at least this many times longer than wide
    dash_gap: float = 2.0  # ... and has another dash within this many dash lengths


@dataclass(frozen=True, slots=True)
class CalloutConfig:
    """The framed detail boxes (:mod:`.callouts`)."""

    side: float = 0.08  # a frame's side is a straight line at least this share of the image's width (height)
    min_side_mm: float = 6.8  # ... and at least this long
    corner_mm: float = 4.2  # how far a side may stop short of the corner (a rounded corner's radius, jitter)
    corner_slack: float = 0.25  # ... plus this share of the frame's height where a side runs along another
    max_area: float = 0.4  # a callout covers at most this share of the image (a page's own border is none)
    band_mm: tuple[float, float] = (0.7, 1.5)  # the bands inside and outside the frame's line that stay blank
    inner_ink: float = 0.002  # share of the inner band drawn, at most: a callout holds its content off its border
    outer_ink: float = 0.02  # ... of the outer band: nothing but a leader line meets the frame from outside
    content: float = 0.8  # a match with this share of its box inside a callout is its content
    content_fill: float = 0.5  # ... unless it fills more than this share of it (a part drawn as a rectangle)


@dataclass(frozen=True, slots=True)
class DetectorConfig:
    """Every setting of the template detector, by stage."""

    template: TemplateConfig = field(default_factory=TemplateConfig)
    chamfer: ChamferConfig = field(default_factory=ChamferConfig)
    search: SearchConfig = field(default_factory=SearchConfig)
    explain: ExplainConfig = field(default_factory=ExplainConfig)
    marks: MarksConfig = field(default_factory=MarksConfig)
    callouts: CalloutConfig = field(default_factory=CalloutConfig)
