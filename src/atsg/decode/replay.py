"""Pass 1 replayed image by image on the detections chosen so far, to try a choice for the next image.

A trial runs the method's own reading of an image (:func:`atsg.method.pass1.read_image`, a "2x" step done
twice as pass 1 does it) on a copy of the state, so that what decoding calls consistent is what the method
will build, and says why a choice is not: a join that no action rule knows, or more new parts of a type in
one image than the catalog counts (no image can show more). An excess over the whole manual is no fault
here: it is what pass 2 corrects, removing the weakest parts of all once it has seen every image, where
refusing it image by image refuses the true parts that come after false ones (a parts list not told apart
from a step uses up every count). A trial says which types it leaves over their count, so that a part
taken below the threshold is never one too many.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

from ..catalog import Catalog
from ..errors import MissingActionError
from ..method.pass1 import read_image
from ..method.state import Live, TypeFacts, Units
from ..model import Detection, Fate, Instance


@dataclass(frozen=True, slots=True)
class Trial:
    """What one image's choice would do: ``fault`` (empty when consistent) and the units it makes (each
    joins a new part, or an assembly, onto another)."""

    fault: str
    units: int
    joined: frozenset[str] = frozenset()  # the types the units join (either side)
    over: frozenset[str] = frozenset()  # the types that would have more parts in all than the catalog counts
    fresh: int = 0  # the new part instances it makes within their types' counts (also when not consistent)
    stale: int = 0  # and past them: look-alikes of parts whose count was used up before this image


@dataclass
class Replay:
    """The pass-1 state after the images decided so far."""

    catalog: Catalog
    facts: TypeFacts
    live: Live = field(default_factory=Live)
    units: Units = field(default_factory=Units)
    instances: list[Instance] = field(default_factory=list)
    made: dict[str, int] = field(default_factory=dict)  # type -> part instances made so far
    image: int = 0
    repeat: int = 1  # the next image's "Nx": its new parts are made N times (spec, "Repeated steps")

    @classmethod
    def of(cls, catalog: Catalog) -> Replay:
        return cls(catalog, TypeFacts.of(catalog))

    def _run(self, dets: tuple[Detection, ...]) -> Trial:
        image = self.image + 1
        start, first = len(self.units.order), self.units.seq
        seen, _ = read_image(self.live, self.units, self.facts, image, dets, self.instances, self.repeat)
        new: dict[str, int] = {}
        for r in seen.records:
            if r.fate is Fate.NEW:
                new[r.label] = new.get(r.label, 0) + 1
        # New parts past a count already used up are no evidence that the image shows something new
        # (a look-alike of a part built in long ago): pass 2 removes them, the weakest of all.
        room = {t: max(0, self.catalog[t].count - self.made.get(t, 0)) for t in new}
        fresh = sum(min(n * self.repeat, room[t]) for t, n in new.items())
        stale = sum(n * self.repeat for n in new.values()) - fresh
        for t, n in new.items():
            shown, count = n * self.repeat, self.catalog[t].count  # a "2x" step makes its new parts twice
            if shown > count:
                return Trial(f"{shown} new {t} in one image, but the catalog counts {count}", 0,
                             fresh=fresh, stale=stale)
            self.made[t] = self.made.get(t, 0) + shown
        over = frozenset(t for t in new if self.made[t] > self.catalog[t].count)
        joins = self.units.order[start:] + [j for j in self.units.after.values() if j.seq > first]
        for j in joins:
            try:
                self.catalog.motion(j.main, j.part)
            except MissingActionError:
                return Trial(f"it would join {j.part} onto {j.main}, which no action rule knows", 0,
                             fresh=fresh, stale=stale)
        joined = frozenset(t for j in joins for t in (j.main, j.part))
        return Trial("", len(joins), joined, over, fresh, stale)

    def trial(self, dets: tuple[Detection, ...]) -> Trial:
        """Return what taking ``dets`` in the next image would do, leaving this state as it is."""
        live, units = copy.deepcopy((self.live, self.units))
        other = Replay(self.catalog, self.facts, live, units, list(self.instances), dict(self.made), self.image,
                       self.repeat)
        return other._run(dets)

    def assemblies(self) -> int:
        """Return how many assemblies (single parts included) are live: what an image could still join."""
        return sum(len(a) for a in self.live.by_main.values())

    def last_main(self) -> str | None:
        """Return the main type of the last unit so far: where pass 2 adds a type never seen."""
        flat = self.units.flat()
        return flat[-1].main if flat else None

    def commit(self, dets: tuple[Detection, ...]) -> None:
        """Take ``dets`` as the next image's detections (a choice :meth:`trial` found consistent)."""
        self._run(dets)
        self.image += 1
