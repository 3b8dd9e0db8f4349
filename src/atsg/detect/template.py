"""The training-free default detector: each part type's template images (crops from the manual's
parts-list page, named by the catalog) matched by :mod:`atsg.detect.chamfer` in every instruction
image (without the step number and dashes, :mod:`atsg.detect.marks`), kept or dropped by explaining
away across part types (:mod:`atsg.detect.explain`, which also suppresses overlaps) against a threshold
per part type. What lies in a callout (a framed detail box repeating a part, :mod:`atsg.detect.callouts`)
is not reported: the step draws that part already.

The threshold of a type is raised above the base one when its template also fits *another* part's
template well (a plain rectangle fits inside many drawings): such a type needs a clearer match. And no
image shows more parts of a type than the catalog counts (one more, for a callout not recognised as
one): past that, the weakest matches of the type are dropped. A fastener drawn far smaller than the
image's other parts is dropped too (:func:`atsg.detect.explain.drawn_to_scale`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import cv2
import numpy as np

from ..errors import AtsgError, DetectorError
from ..ingest.folder import image_dpi, read_image
from ..ingest.model import InstructionImage, grey
from ..io.inputs import confined
from ..model import Detection
from .base import DetectorBase, DetectorInput
from .callouts import callouts, inside
from .chamfer import Pose, Template, distinct_poses, ink_of, make_pose
from .config import DetectorConfig, ipx
from .explain import drawn_to_scale, explain_away
from .nms import nms, reading_order
from .search import Hit, Scene, coarse_candidates, refine

_Key = tuple[int, int, int, tuple[int, bool], float]  # template, scale index, pooling, pose, dpi


class TemplateDetector(DetectorBase):
    """Chamfer template matching over scales and poses; see the module's docstring."""

    def __init__(self, templates: tuple[Template, ...], thresholds: Mapping[str, float],
                 config: DetectorConfig | None = None, limits: Mapping[str, int] | None = None,
                 fasteners: frozenset[str] = frozenset()) -> None:
        self.templates = templates
        self.thresholds = dict(thresholds)
        self.limits = dict(limits or {})
        self.fasteners = fasteners  # the types the catalog names fasteners (see drawn_to_scale)
        self.config = config or DetectorConfig()
        self.poses = tuple(distinct_poses(t, self.config.chamfer) for t in templates)
        self._cache: dict[_Key, Pose | None] = {}
        self._kept = 0

    def __getstate__(self) -> dict[str, object]:
        # The coarse poses go along, so that a worker process starts warm (a few MB, pickled once per worker).
        ship = self.config.template.ship_bytes
        coarse = {k: p for k, p in self._cache.items() if k[2] > 1 or p is None or p.nbytes <= ship}
        return {"templates": self.templates, "thresholds": self.thresholds, "config": self.config,
                "limits": self.limits, "fasteners": self.fasteners, "cache": coarse}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__init__(state["templates"], state["thresholds"], state["config"], state.get("limits"),  # type: ignore[misc]
                      state.get("fasteners", frozenset()))
        for key, pose in (state.get("cache") or {}).items():  # type: ignore[attr-defined]
            self._cache[key] = pose
            self._kept += 0 if pose is None else pose.nbytes

    def threshold(self, label: str) -> float:
        """Return the threshold of part type ``label``."""
        return self.thresholds.get(label, self.config.template.threshold)

    def hits(self, scene: Scene, within: tuple[float, float] = (0.0, math.inf), floor: float = 1.0) -> list[Hit]:
        """Return every match (at scales ``within`` the range given) scoring at least ``floor`` times
        its type's threshold, before suppression across types."""
        found: list[Hit] = []
        cfg = self.config.template
        for i, t in enumerate(self.templates):
            threshold = self.threshold(t.label) * floor
            cache: dict[tuple[int, int, tuple[int, bool], float], Pose | None] = {}
            for (ti, si, f, pose, dpi), p in self._cache.items():
                if ti == i:
                    cache[(si, f, pose, dpi)] = p
            coarse = coarse_candidates(scene, t, i, self.poses[i], threshold, cache, within)
            for hit in coarse:
                fine = refine(scene, t, hit, threshold, cache)
                if fine.score >= threshold:
                    found.append(fine)
            for (si, f, pose, dpi), p in cache.items():
                # Poses are kept for the next image while they fit the budget; past it a big part's
                # full-resolution poses are made again, or the cache would grow to gigabytes.
                key = (i, si, f, pose, dpi)
                if key in self._cache:
                    continue
                size = 0 if p is None else p.nbytes
                if size <= cfg.keep_bytes and self._kept + size <= cfg.budget_bytes:
                    self._cache[key] = p
                    self._kept += size
        return found

    def pose_of(self, hit: Hit, dpi: float) -> Pose | None:
        """Return the full-resolution pose ``hit`` was scored with in an image at ``dpi``."""
        chamfer = self.config.chamfer
        si = chamfer.scales.index(hit.scale)
        key = (hit.template, si, 1, hit.pose, dpi)
        if key in self._cache:
            return self._cache[key]
        return make_pose(self.templates[hit.template], hit.scale, hit.pose[0], hit.pose[1], 1, chamfer, dpi)

    def __call__(self, image: InstructionImage) -> tuple[Detection, ...]:
        cfg = self.config
        # Matching runs at the image's dpi, or at match_dpi for a finer image (resampled to it).
        dpi = min(image.dpi, cfg.template.match_dpi)
        pixels = grey(image.pixels)
        w, h = image.size
        if dpi < image.dpi:
            size = (max(1, round(w * dpi / image.dpi)), max(1, round(h * dpi / image.dpi)))
            pixels = np.asarray(cv2.resize(pixels, size, interpolation=cv2.INTER_AREA), dtype=np.uint8)
        back = image.dpi / dpi
        # White padding lets a part touching the image's edge be matched with its ring of white.
        pad = ipx(cfg.template.pad_mm, dpi)
        padded = np.pad(pixels, pad, constant_values=255)
        scene = Scene(padded, cfg, dpi)
        boxes = callouts(ink_of(padded, cfg.chamfer.ink), cfg.callouts, dpi)
        share = cfg.template.candidates
        candidates = self.hits(scene, floor=cfg.template.rescue * min(1.0, share))
        label = self._label
        thresholds = {t.label: self.threshold(t.label) for t in self.templates}
        own = [h for h in candidates if h.score >= cfg.template.rescue * thresholds[label(h)]]
        weaker = [h for h in candidates if h.score < cfg.template.rescue * thresholds[label(h)]]
        dets = []
        shown: dict[str, int] = {}
        kept = explain_away(scene, own, label, thresholds, lambda hit: self.pose_of(hit, dpi),
                            cfg.template.overlap, cfg.explain, weaker, share)
        # A part repeated in a callout is drawn in the step already (and larger: it would tell a wrong scale).
        drawn = [hit for hit in kept if not any(inside(hit.box, c, cfg.callouts) for c in boxes)]
        for hit in drawn_to_scale(drawn, label, thresholds, self.fasteners, cfg.explain):
            name = label(hit)  # best first: past its limit a type's weaker matches are dropped
            shown[name] = shown.get(name, 0) + 1
            if name in self.limits and shown[name] > self.limits[name]:
                continue
            x1, y1, x2, y2 = ((v - pad) * back for v in hit.box)
            box = (round(max(0.0, x1), 1), round(max(0.0, y1), 1), round(min(w, x2), 1), round(min(h, y2), 1))
            dets.append(Detection(name, round(hit.score, 4), box))
        return reading_order(dets)

    def _label(self, hit: Hit) -> str:
        return self.templates[hit.template].label


def load_template(label: str, path: Path, config: DetectorConfig, root: Path | None = None) -> Template:
    """Read one template image (inside ``root``, the catalog's folder, if given; at the dpi its file
    states, else the config's ``template_dpi``); raise :class:`DetectorError` naming it if missing,
    unreadable, empty or outside ``root``."""
    if root is not None:
        confined(path, root, "template")  # before its existence is told
    if not path.exists():
        raise DetectorError(f"template of {label!r}: no such file", path)
    if path.is_file() and path.stat().st_size == 0:
        raise DetectorError(f"template of {label!r}: the file is empty", path)
    try:
        pixels = read_image(path, root)
        dpi = image_dpi(path) or config.template.template_dpi
    except AtsgError as exc:
        raise DetectorError(f"template of {label!r}: {exc.message}", path) from None
    try:
        return Template.prepare(label, grey(pixels), config.chamfer, dpi)
    except DetectorError as exc:
        raise DetectorError(f"template of {label!r}: {exc.message}", path) from None


def calibrate(detector: TemplateDetector, base: float) -> dict[str, float]:
    """Return each type's threshold: ``base``, raised to a margin above the best score its templates
    reach on *another* type's template where that part's own match does not suppress it (capped, so
    that a type stays detectable). Matching the templates against each other also fills the
    detector's cache of template poses."""
    templates = detector.templates
    cfg = detector.config.template
    labels = {t.label for t in templates}
    out = dict.fromkeys(labels, base)
    if len(labels) < 2:
        return out
    saved = detector.thresholds
    detector.thresholds = dict.fromkeys(labels, base * cfg.calibration_floor)
    try:
        for t in templates:
            pad = max(ipx(cfg.pad_mm, t.dpi), int(max(t.grey.shape) * cfg.calibration_pad))
            canvas = np.pad(t.grey, pad, constant_values=255)
            hits = detector.hits(Scene(canvas, detector.config, t.dpi))
            if not hits:
                continue
            # What suppression across types removes (a fit inside the part, beaten by the part's own
            # match) is no danger in a manual either: only the fits that survive it count.
            keep = nms(np.array([h.box for h in hits], np.float32), np.array([h.score for h in hits], np.float32),
                       cfg.overlap)
            for i in keep:
                other = templates[hits[i].template].label
                if other != t.label:
                    out[other] = min(cfg.max_threshold, max(out[other], hits[i].score + cfg.confusion_margin))
    finally:
        detector.thresholds = saved
    return out


def to_scale(templates: Sequence[Template], fasteners: frozenset[str]) -> frozenset[str]:
    """Return the ``fasteners`` whose drawn scale may be weighed against the bodies' (see
    :func:`~atsg.detect.explain.drawn_to_scale`): those whose templates are all drawn at a resolution some
    body's template is drawn at, one parts list's. A catalog read from a manual has its hardware cut from
    the inventory, drawn 3-10 times larger than in the steps, and states a guessed resolution for it
    (5.5 times the page's), while its bodies are cut from the steps: such a fastener's scale says
    nothing against theirs (Lack's and Agam's true screws and bolts were dropped as drawn too small)."""
    bodies = {round(t.dpi, 3) for t in templates if t.label not in fasteners}
    if not bodies:
        return fasteners
    return frozenset(f for f in fasteners if {round(t.dpi, 3) for t in templates if t.label == f} <= bodies)


def create(config: DetectorInput, settings: DetectorConfig | None = None,
           auto_thresholds: bool = True) -> TemplateDetector:
    """Return the template detector of the catalog's ``templates``; raise :class:`DetectorError` when
    the catalog names none, or one is missing, unreadable or blank."""
    cfg = settings or DetectorConfig()
    templates: list[Template] = []
    for part in config.catalog.parts:
        for rel in part.templates:
            templates.append(load_template(part.name, config.catalog_dir / rel, cfg, config.catalog_dir))
    if not templates:
        where = config.catalog_path or "the catalog"
        raise DetectorError("the template detector needs template images: give parts 'templates:' "
                            "(crops of the parts-list page, relative to the catalog)", where)
    base = config.threshold if config.threshold is not None else cfg.template.threshold
    # No image shows more of a type than the product holds, and a few more in a callout not recognised.
    limits = {p.name: p.count + cfg.template.callout_extra for p in config.catalog.parts}
    fasteners = to_scale(templates, frozenset(p.name for p in config.catalog.parts if p.is_fastener))
    detector = TemplateDetector(tuple(templates), {t.label: base for t in templates}, cfg, limits=limits,
                                fasteners=fasteners)
    if auto_thresholds and config.threshold is None:
        detector.thresholds = calibrate(detector, base)
    return detector
