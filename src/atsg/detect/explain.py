"""Explaining away: which of the template matches of one image to keep, and their final scores.

Plain non-maximum suppression judges every match alone. In an assembly drawing parts overlap: screws
stand on a plate, a plate lies on a seat, and every line of the screw inside the plate's silhouette
counts as clutter against the plate (:func:`atsg.detect.search.oriented_at`'s precision). So matches
are accepted greedily, best first, and each accepted one *claims* the drawn pixels it explains; the
matches it overlaps are rescored without holding those pixels against them. A score only rises by this,
so candidates are gathered a little below their threshold and must reach it to be kept.

A match is not kept when more than ``redundant`` (30%) of the lines it explains are explained already by the matches
kept before it: it reads lines that belong to other parts (a star fitted across a seat and the plate on
it), and a real part, even half hidden, shows lines of its own. Two rules suppress what an accepted match
makes redundant besides: another match overlapping it by more than
``overlap`` IoU (whatever its type), and a match of the *same* type nested in it (or it in that
match) at a clearly different scale (``scale_gap``), which is the template fitting the outline of a bigger drawing
(a plate's rectangle fitting the seat it lies on): one camera draws one type at one size in an image.

The same camera draws every part of an image at one scale: :func:`drawn_to_scale` drops the fastener
matches drawn much smaller than the image's other parts (a screw's template fitted at half its size on
a leg's outline, or on the head of a screw driven in already, in the generated stools' glide step). A
fastener match is always a new part to the method, so a false one always costs a join; a body match at
the wrong size is most often a real part found with a poor box (a leg fitted along half its length),
which still tells that its assembly is there, so bodies are left alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from .chamfer import Pose
from .config import ExplainConfig
from .nms import iou
from .search import Hit, Scene, claim, claimed_share, oriented_at


def _nested(a: Hit, b: Hit, config: ExplainConfig) -> bool:
    """Return whether same-type ``a`` and ``b`` are one drawing fitted twice at different scales."""
    w = min(a.box[2], b.box[2]) - max(a.box[0], b.box[0])
    h = min(a.box[3], b.box[3]) - max(a.box[1], b.box[1])
    if w <= 0 or h <= 0:
        return False
    smaller = min((a.box[2] - a.box[0]) * (a.box[3] - a.box[1]), (b.box[2] - b.box[0]) * (b.box[3] - b.box[1]))
    ratio = max(a.scale, b.scale) / min(a.scale, b.scale)
    return smaller > 0 and w * h / smaller > config.nested and ratio >= config.scale_gap


def _overlaps(a: Hit, b: Hit) -> bool:
    return a.box[0] < b.box[2] and b.box[0] < a.box[2] and a.box[1] < b.box[3] and b.box[1] < a.box[3]


def explain_away(scene: Scene, hits: Sequence[Hit], label: Callable[[Hit], str],
                 thresholds: Mapping[str, float], pose_of: Callable[[Hit], Pose | None],
                 overlap: float, config: ExplainConfig, weaker: Sequence[Hit] = (), share: float = 1.0) -> list[Hit]:
    """Return the matches kept (best first, with their final scores) from candidate ``hits`` of one
    image; ``label`` names a hit's type, ``pose_of`` gives the full-resolution pose it was scored with
    (None: it is kept with its score as it is).

    With ``share`` below 1 (decoding's candidates, :mod:`atsg.decode.floor`), the matches kept at the
    thresholds come first, exactly as without it, and then what they leave of ``hits`` and of ``weaker``
    (matches gathered only for decoding) is explained away down to ``share`` of the thresholds: a weak
    candidate never displaces a part the detector keeps, so decoding can always fall back on its choice."""
    claimed = np.zeros(scene.ink.shape, np.float32)  # the drawn pixels the kept matches explain
    kept: list[Hit] = []
    remaining = _accept(scene, list(hits), kept, claimed, label, thresholds, pose_of, overlap, config)
    if share < 1.0:
        rest = remaining + [h for h in weaker if not any(_suppresses(k, h, label, overlap, config) for k in kept)]
        lowered = {k: v * share for k, v in thresholds.items()}
        _accept(scene, rest, kept, claimed, label, lowered, pose_of, overlap, config)
    return kept


def drawn_to_scale(hits: Sequence[Hit], label: Callable[[Hit], str], thresholds: Mapping[str, float],
                   fasteners: frozenset[str], config: ExplainConfig) -> list[Hit]:
    """Return ``hits`` (one image's, in their order) without the fastener matches drawn at less than
    1 / ``fastener_scale`` of the image's scale: the median, weighted by box area (large drawings are
    the surest), of the scales of the matches at or above their thresholds. A scale is a match's size
    against its template's in the parts list, so that the image's scale reads the same off every type."""
    sure = [h for h in hits if h.score >= thresholds[label(h)]]
    if not sure or not fasteners:
        return list(hits)
    weights = np.array([max(1e-9, (h.box[2] - h.box[0]) * (h.box[3] - h.box[1])) for h in sure])
    logs = np.array([math.log(h.scale) for h in sure])
    order = np.argsort(logs, kind="stable")
    cumulative = np.cumsum(weights[order])
    median = float(logs[order][int(np.searchsorted(cumulative, cumulative[-1] / 2))])
    least = median - math.log(config.fastener_scale)
    return [h for h in hits if label(h) not in fasteners or math.log(h.scale) >= least]


def _suppresses(best: Hit, h: Hit, label: Callable[[Hit], str], overlap: float, config: ExplainConfig) -> bool:
    return iou(h.box, best.box) > overlap or (label(h) == label(best) and _nested(h, best, config))


def _accept(scene: Scene, remaining: list[Hit], kept: list[Hit], claimed: np.ndarray, label: Callable[[Hit], str],
            thresholds: Mapping[str, float], pose_of: Callable[[Hit], Pose | None], overlap: float,
            config: ExplainConfig) -> list[Hit]:
    """Accept matches of ``remaining`` into ``kept`` (claiming their pixels in ``claimed``) while one
    reaches its threshold; return the matches left, neither accepted nor suppressed."""
    while remaining:
        ready = [h for h in remaining if h.score >= thresholds[label(h)]]
        if not ready:
            break
        best = max(ready, key=lambda h: h.score)
        pose = pose_of(best)
        x, y = (0, 0) if pose is None else (round(best.box[0]) - pose.pad, round(best.box[1]) - pose.pad)
        if pose is not None and kept and claimed_share(scene, pose, x, y, claimed) > config.redundant:
            remaining.remove(best)
            continue
        kept.append(best)
        remaining = [h for h in remaining if h is not best and not _suppresses(best, h, label, overlap, config)]
        if pose is None:
            continue
        claim(scene, pose, x, y, claimed, config.claim)
        for i, h in enumerate(remaining):
            # A look-alike that the claims would forgive its other lines (a leg of the base taken for a
            # cylinder) explains lines already claimed, and the redundancy test above drops it.
            q = pose_of(h) if _overlaps(best, h) else None
            if q is None:
                continue
            s = oriented_at(scene, q, round(h.box[0]) - q.pad, round(h.box[1]) - q.pad, claimed)
            if s > h.score:
                remaining[i] = Hit(h.box, min(1.0, s), h.template, h.scale, h.pose)
    return remaining
