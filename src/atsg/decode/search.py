"""The choice for one image: the consistent set of its candidates with the highest total margin.

A candidate's margin is its score less its type's threshold, so that the detector's own choice (all
candidates at or above the threshold) is the best set when it is consistent, a candidate above the
threshold is refused only when it breaks consistency, and one below it is taken only when the image
must keep a new part and no better one does. Within a type the better-scoring candidates go first, so
a choice is how many of each type to take: a branch and bound over those numbers, each complete choice
tried by replaying pass 1 (:mod:`.replay`), the bound being the margins still to be had. When it would
try more than ``limit`` choices, it falls back to the greedy choice (best candidate first, each kept
while the set stays consistent) and says so.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass

from ..model import Detection
from .replay import Replay

EPS = 1e-6  # a candidate exactly at its threshold is taken, as the detector takes it
LIMIT = 4096


@dataclass(frozen=True, slots=True)
class Choice:
    """The positions taken among the image's candidates, their total margin, the units they make (``new``),
    whether the search was exact, and how many choices it tried."""

    taken: tuple[int, ...]
    margin: float
    new: int
    exact: bool
    tried: int


def margins(dets: tuple[Detection, ...], thresholds: Mapping[str, float], default: float) -> list[float]:
    """Return each candidate's score less its type's threshold (nudged so that the threshold itself counts)."""
    return [d.score - thresholds.get(d.label, default) + EPS for d in dets]


class _Search:
    def __init__(self, replay: Replay, dets: tuple[Detection, ...], gain: list[float], limit: int) -> None:
        self.replay, self.dets, self.gain, self.limit = replay, dets, gain, limit
        groups: dict[str, list[int]] = {}
        for p, d in enumerate(dets):
            groups.setdefault(d.label, []).append(p)
        self.groups = [sorted(g, key=lambda p: -gain[p]) for g in groups.values()]
        # Each type's choices: take its best n, for n = 0..k, as (total margin, n), best first. No image
        # shows more parts of a type than the product has, so n stops at the catalog's count.
        counts = [replay.catalog[dets[g[0]].label].count for g in self.groups]
        self.options = [sorted(((sum(gain[p] for p in g[:n]), n) for n in range(min(len(g), c) + 1)),
                               key=lambda o: -o[0]) for g, c in zip(self.groups, counts, strict=True)]
        order = sorted(range(len(self.groups)), key=lambda i: -self.options[i][0][0])
        self.groups = [self.groups[i] for i in order]
        self.options = [self.options[i] for i in order]
        # rest[i]: the most the types from i on can still add (their best options).
        self.must: frozenset[str] = frozenset()
        self.rescuing = False  # a candidate below its threshold may then be taken only within its type's count
        self.rest = [*list(itertools.accumulate(reversed([o[0][0] for o in self.options])))[::-1], 0.0]
        self.tried = 0

    def taken(self, counts: list[int]) -> tuple[int, ...]:
        return tuple(sorted(p for g, n in zip(self.groups, counts, strict=True) for p in g[:n]))

    def attempt(self, taken: tuple[int, ...]) -> tuple[bool, int]:
        self.tried += 1
        trial = self.replay.trial(tuple(self.dets[p] for p in taken))
        too_many = self.rescuing and any(self.gain[p] <= 0 and self.dets[p].label in trial.over for p in taken)
        return not trial.fault and not too_many and self.must <= trial.joined, trial.units

    def run(self, need_new: bool, best: Choice | None) -> tuple[Choice | None, bool]:
        """Return the best consistent choice (with a new part, if ``need_new``) and whether the search ended
        within the limit."""
        found = best
        self.rescuing = need_new
        counts = [0] * len(self.groups)

        def visit(i: int, margin: float) -> bool:
            nonlocal found
            if self.tried >= self.limit:
                return False
            if found is not None and margin + self.rest[i] <= found.margin:
                return True
            if i == len(self.groups):
                taken = self.taken(counts)
                ok, new = self.attempt(taken)
                if ok and (new > 0 or not need_new):
                    found = Choice(taken, margin, new, True, self.tried)
                return True
            for m, n in self.options[i]:
                counts[i] = n
                if not visit(i + 1, margin + m):
                    return False
            counts[i] = 0
            return True

        complete = visit(0, 0.0)
        return found, complete

    def greedy(self, need_new: bool) -> Choice:
        self.rescuing = need_new
        taken: list[int] = []
        new = 0
        for p in sorted(range(len(self.dets)), key=lambda p: -self.gain[p]):
            if self.gain[p] <= 0 and (new > 0 or not need_new):
                break
            trial = tuple(sorted((*taken, p)))
            ok, made = self.attempt(trial)
            if ok:
                taken, new = list(trial), made
        return Choice(tuple(taken), sum(self.gain[p] for p in taken), new, False, self.tried)


def _shows_new(replay: Replay, dets: tuple[Detection, ...], gain: list[float]) -> bool:
    """Return whether the image shows something new, by the detector's own choice there (its candidates
    at or above their thresholds): a new part of a type whose count is not used up yet; or, where
    assemblies are still apart, anything (the chair's last step, where the detector keeps only parts
    of the base and the seat assembly is to be joined onto it); or, making no part past its count, a
    join no rule knows. An image where it kept nothing (an empty image, a parts list not told apart),
    or, once all is one assembly, only parts built in and look-alikes of them past their counts (the
    finished stool turned over: a second seat), shows nothing new, and nothing there is forced in: a
    weak candidate taken there to join something is a false part (a screw head on the turned-over
    stool, whose last screw the detector missed in the step that shows it, where pass 2 adds it)."""
    own = tuple(d for d, g in zip(dets, gain, strict=True) if g > 0)
    if not own:
        return False
    if replay.assemblies() > 1:
        return True
    trial = replay.trial(own)
    return trial.fresh > 0 or (bool(trial.fault) and not trial.stale)


def choose(replay: Replay, dets: tuple[Detection, ...], gain: list[float], limit: int = LIMIT,
           must: frozenset[str] = frozenset()) -> Choice:
    """Return the choice for the image of candidates ``dets`` (margins ``gain``) after ``replay``'s images.

    The empty choice is always consistent; when the best consistent choice makes no unit but some
    consistent choice would, and the detector's own choice in the image shows a new part, the best of
    those is taken instead (an image that shows new parts keeps at least one, joined to what it goes on).
    With ``must``, the best choice whose units join those types is taken, if there is one."""
    search = _Search(replay, dets, gain, limit)
    if must:
        search.must = must
        forced, complete = search.run(False, None)
        if forced is not None:
            return Choice(forced.taken, forced.margin, forced.new, complete, search.tried)
        search.must, search.limit = frozenset(), search.tried + limit
    best, complete = search.run(False, Choice((), 0.0, 0, True, 0))
    if not complete:
        greedy = search.greedy(False)
        best = greedy if best is None or greedy.margin > best.margin else best
    assert best is not None
    if best.new == 0 and _shows_new(replay, dets, gain):
        search.limit = search.tried + limit
        with_new, complete_new = search.run(True, None)
        if not complete_new:
            greedy = search.greedy(True)
            if greedy.new > 0 and (with_new is None or greedy.margin > with_new.margin):
                with_new = greedy
        if with_new is not None and with_new.new > 0:
            best = with_new
        complete = complete and complete_new
    return Choice(best.taken, best.margin, best.new, complete, search.tried)
