"""Decoding against the ATSG: from a detector's candidates (scores down to a floor) to the detections the
method builds from, chosen so that the ATSG stays consistent.

Image by image, in order, the decoder takes the set of the image's candidates with the highest total
margin (score less the type's threshold) such that, replaying pass 1 on what was taken so far,

* every join it makes is one the catalog's action rules know,
* no image makes more new parts of a type than the catalog counts (no image can show more; an excess
  over the whole manual is left to pass 2, which removes the weakest of all once it has seen every
  image: refusing it image by image refused the true parts that came after false ones), and
* an image that shows new parts keeps at least one, joined to what it goes on: when the best set
  makes no unit but another consistent set would, the best of those is taken, below the threshold
  if need be (a step joins something; a missed part is found again among the weaker candidates), but
  never a part below the threshold past its type's count. An image shows new parts when the
  detector's own choice there makes a part within its type's count, or, while assemblies are still
  apart, keeps anything (:func:`.search.choose`); an image where it kept nothing, or, once all is
  one assembly, only parts built in and look-alikes past their counts (the finished product turned
  over), shows none, and nothing is forced in there.

Pass 2 adds a type that no image kept onto the final product; where no action rule joins it there,
the decoder goes back and takes the type's best candidate in the image where it scored best (when a
consistent choice there holds it), and says so in :attr:`Decoded.repairs`.

The search is exact (branch and bound over how many candidates of each type to take, :mod:`.search`)
up to a limit of tried choices, and greedy past it, which :attr:`Decoded.fallbacks` reports. The
spec's method then runs unchanged on :attr:`Decoded.manual`. Decoding never does worse than the
detector: when its choice builds no consistent ATSG but the detector's own does, the detector's is
kept, and :attr:`Decoded.reverted` says so. Every candidate gets a :class:`Verdict`:
taken or refused, and why. Pure: plain values in, plain values out; it works for any detector.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

from ..catalog import Catalog
from ..errors import AtsgError, MissingActionError
from ..method import build
from ..model import Box, Detection, Image, Manual
from .replay import Replay
from .search import LIMIT, choose, margins

DEFAULT_THRESHOLD = 0.25  # for candidates of a detector that has no threshold of its own (labels)
TAKEN = "taken"
BELOW = "below the threshold"


@dataclass(frozen=True, slots=True)
class Verdict:
    """One candidate of instruction image ``step`` (1-based; ``position`` among its candidates): taken
    or not, and why."""

    step: int
    image: str
    position: int
    label: str
    score: float
    box: Box | None
    threshold: float
    taken: bool
    reason: str


@dataclass(frozen=True, slots=True)
class Decoded:
    """The manual of the chosen detections, a verdict per candidate, the images searched greedily, the
    types taken again where pass 2 could not have added them, and why decoding's choice was given up for
    the detector's own (empty when it was not)."""

    manual: Manual
    verdicts: tuple[Verdict, ...]
    fallbacks: tuple[str, ...]
    repairs: tuple[str, ...] = ()
    reverted: str = ""

    @property
    def refused(self) -> tuple[Verdict, ...]:
        """The candidates at or above their threshold that decoding refused."""
        return tuple(v for v in self.verdicts if not v.taken and v.reason != BELOW)

    @property
    def rescued(self) -> tuple[Verdict, ...]:
        """The candidates below their threshold that decoding took."""
        return tuple(v for v in self.verdicts if v.taken and v.score < v.threshold)


def _verdicts(step: int, name: str, dets: tuple[Detection, ...], taken: tuple[int, ...], before: Replay,
              limits: list[float], forced: frozenset[str]) -> list[Verdict]:
    chosen = set(taken)
    out = []
    for p, d in enumerate(dets):
        t = limits[p]
        if p in chosen:
            reason = TAKEN if d.score >= t else f"taken below the threshold {t:g}: " + (
                f"no image kept a {d.label}, and pass 2 could not have added it" if d.label in forced else
                "the image shows new parts, and this makes the best consistent set that joins one")
        elif d.score < t:
            reason = BELOW
        else:
            fault = before.trial(tuple(dets[q] for q in sorted((*taken, p)))).fault
            reason = (f"refused: {fault}" if fault else
                      "refused: a set of higher total score is consistent without it")
        out.append(Verdict(step, name, p, d.label, d.score, d.box, t, p in chosen, reason))
    return out


def decode(catalog: Catalog, manual: Manual, thresholds: Mapping[str, float] | float = DEFAULT_THRESHOLD,
           limit: int = LIMIT) -> Decoded:
    """Return the decoding of ``manual``'s candidates (see the module's docstring); ``thresholds`` is
    the detector's threshold, per type or one for all."""
    per_type = thresholds if isinstance(thresholds, Mapping) else {}
    default = thresholds if not isinstance(thresholds, Mapping) else DEFAULT_THRESHOLD
    force: dict[int, frozenset[str]] = {}
    repairs: list[str] = []
    decoded, replay = _decode(catalog, manual, per_type, default, limit, force)
    for _ in catalog.names:
        main = replay.last_main()
        unjoinable = [t for t in catalog.names if not replay.made.get(t) and main is not None and main != t
                      and not _knows(catalog, main, t)]
        best = _best_candidate(manual, unjoinable, force)
        if best is None:
            break
        step, kind = best
        force[step] = force.get(step, frozenset()) | {kind}
        again, again_replay = _decode(catalog, manual, per_type, default, limit, force)
        if not again_replay.made.get(kind):
            break  # no consistent choice holds it: pass 2 will say what is wrong
        repairs.append(f"{kind} was kept in no image, and pass 2 could only add it onto {main}, which no action "
                       f"rule joins: took its best candidate, in image {step}")
        decoded, replay = again, again_replay
    return _never_worse(catalog, manual, Decoded(decoded.manual, decoded.verdicts, decoded.fallbacks, tuple(repairs)),
                        per_type, default)


REVERTED = "decoding's choice built no consistent ATSG where the detector's own did: kept the detector's"


def _own(im: Image, per_type: Mapping[str, float], default: float) -> Image:
    """Return ``im`` with the candidates the detector keeps on its own: those at or above their threshold."""
    return dataclasses.replace(im, detections=tuple(d for d in im.detections if d.score >= per_type.get(d.label,
                                                                                                       default)))


def _never_worse(catalog: Catalog, candidates: Manual, decoded: Decoded, per_type: Mapping[str, float],
                 default: float) -> Decoded:
    """Return ``decoded``, or the detector's own choice (every candidate at or above its threshold) when
    that builds a consistent ATSG and decoding's does not: the image-by-image search cannot see what
    pass 2 will make of every image together."""
    own = Manual(tuple(_own(im, per_type, default) for im in candidates.images), candidates.source)
    if own == decoded.manual or _consistent(catalog, decoded.manual) or not _consistent(catalog, own):
        return decoded
    verdicts = tuple(dataclasses.replace(v, taken=v.score >= v.threshold, reason=TAKEN if v.score >= v.threshold
                                         else BELOW) for v in decoded.verdicts)
    return Decoded(own, verdicts, decoded.fallbacks, (), REVERTED)


def _consistent(catalog: Catalog, manual: Manual) -> bool:
    try:
        return build(catalog, manual).consistent
    except AtsgError:
        return False


def _knows(catalog: Catalog, main: str, part: str) -> bool:
    try:
        catalog.motion(main, part)
    except MissingActionError:
        return False
    return True


def _best_candidate(manual: Manual, kinds: list[str], force: Mapping[int, frozenset[str]]) -> tuple[int, str] | None:
    """Return (step, type) of the best-scoring candidate of any of ``kinds`` not forced already."""
    best: tuple[float, int, str] | None = None
    for step, im in enumerate(manual.steps, start=1):
        for d in im.detections:
            if d.label in kinds and d.label not in force.get(step, frozenset()) and (best is None or d.score > best[0]):
                best = (d.score, step, d.label)
    return None if best is None else (best[1], best[2])


def _decode(catalog: Catalog, manual: Manual, per_type: Mapping[str, float], default: float, limit: int,
            force: Mapping[int, frozenset[str]]) -> tuple[Decoded, Replay]:
    replay = Replay.of(catalog)
    images: list[Image] = []
    verdicts: list[Verdict] = []
    fallbacks: list[str] = []
    step = 0
    for im in manual.images:
        if im.kind != "step":
            images.append(_own(im, per_type, default))  # a parts list: its weak candidates are of no use
            continue
        step += 1
        dets = im.detections
        replay.repeat = im.repeat  # a "2x" step makes its new parts twice: the counts must leave room for both
        gain = margins(dets, per_type, default)
        choice = choose(replay, dets, gain, limit, force.get(step, frozenset()))
        if not choice.exact:
            fallbacks.append(f"image {step} ({im.name}): {len(dets)} candidates needed more than {limit} tries; "
                             "decoded greedily")
        limits = [per_type.get(d.label, default) for d in dets]
        verdicts.extend(_verdicts(step, im.name, dets, choice.taken, replay, limits, force.get(step, frozenset())))
        taken = tuple(dets[p] for p in choice.taken)
        replay.commit(taken)
        images.append(dataclasses.replace(im, detections=taken))
    return Decoded(Manual(tuple(images), manual.source), tuple(verdicts), tuple(fallbacks)), replay


__all__ = ["DEFAULT_THRESHOLD", "REVERTED", "Decoded", "Verdict", "decode"]
