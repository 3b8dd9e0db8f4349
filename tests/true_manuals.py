"""Hypothesis strategies for true manuals (tests/test_properties.py): :func:`true_manuals` draws a true
assembly (sub-assemblies built in their own images and merged later, fasteners joined after their body
parts or in the next image) the way a manual draws it, with assembled parts occluded, optional misses of
a part in the image that joins it and optional false detections, and says what the builder must make of
it (:class:`TrueManual`). Only manuals that the spec says must converge are generated; the rules that
keep them so are spelled out in :class:`_Plan`. Random catalogs and detections are in tests/strategies.py.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from hypothesis import strategies as st

from atsg.catalog import Catalog, parse_catalog
from atsg.io.detections import parse_detections
from atsg.model import Manual

from .strategies import BODY_NAMES, FASTENER_NAMES, HANDS, MOTIONS, boxes, det_value, rule


@dataclass(frozen=True, slots=True)
class TrueManual:
    """A generated manual of a true assembly, and what the builder must make of it.

    ``added``/``removed`` are the count check's corrections per type that the spec implies: a part
    missed in the image that joins it (and not drawn late) is added, a false or redrawn detection that
    survives ``min_score`` is removed, and one of each of a type cancel out. ``steps`` says in words what
    each image shows (for reports); ``redrawn`` counts inserted fasteners drawn again.
    """

    catalog: Catalog
    catalog_data: dict[str, Any]
    document: dict[str, Any]
    manual: Manual
    min_score: float
    added: dict[str, int]
    removed: dict[str, int]
    final_main: str
    steps: tuple[str, ...]
    redrawn: int = 0

    @property
    def clean(self) -> bool:
        return not self.added and not self.removed


@dataclass(slots=True)
class _Asm:
    """A live assembly as pass 1 will see it: ``held`` are the true subordinate parts that pass 1
    knows of (so the body ones may be drawn), ``phantom`` the false detections it took for parts,
    ``missed`` the true parts left out of the image that joined them (pass 1 does not know of them)."""

    main: str
    held: Counter[str] = field(default_factory=Counter)
    phantom: Counter[str] = field(default_factory=Counter)
    missed: Counter[str] = field(default_factory=Counter)  # parts joined but not detected (yet)
    has_units: bool = False

    def claims(self, type_: str) -> bool:
        """Could a detection of ``type_`` be matched to this assembly (spec pass 1, steps 1-2)?"""
        return self.main == type_ or self.held[type_] + self.phantom[type_] > 0


_TRUE_SCORE = st.floats(0.6, 1.0)
_FALSE_SCORE = st.floats(0.05, 0.5)


class _Plan:
    """Draws a true assembly image by image and renders each image's detections.

    Rules that keep the manual inside what the spec promises (and outside its known limits):
    * no two live assemblies share a main type (told apart only by recency, a known limit), and every
      live assembly has a body main;
    * a detection of type T (a new T, a visible assembled T, a false T) appears only in an image that
      shows every live assembly that could claim it (main T or holding T); with a new or false T each
      of them shows its main and every T it holds, so pass 1's step 2 uses up exactly the held ones;
    * an assembly's main may be occluded only if it shows a body part that no other live assembly claims;
    * assembled fasteners are never drawn (they show only as heads); a fastener-only image follows an
      image with units, so it fastens what that image built;
    * a part may be missed in the image that joins it unless it is that image's main or the miss
      leaves fewer than two inputs; it may be drawn late, as a new part beside its assembly in a later
      image (the paper's fifth caster), else the count check adds it;
    * a false detection scores below every true one, is a fastener or a body ranking below the
      image's main, and of a body type only once no true part of that type is left to draw; an
      inserted fastener may be drawn again (pass 1 takes it for a new one, the count check removes one).
    """

    def __init__(self, draw: st.DrawFn, catalog: Catalog, misses: bool, false: bool) -> None:
        self.draw = draw
        self.catalog = catalog
        self.misses = misses
        self.false = false
        self.pool: Counter[str] = Counter({p.name: p.count for p in catalog.parts})
        self.live: list[_Asm] = []
        self.last: _Asm | None = None  # the output of the previous image, when that image had units
        self.images: list[dict[str, Any]] = []
        self.steps: list[str] = []
        self.surplus: list[tuple[str, float]] = []  # false and redrawn detections: (type, score)
        self.redrawn = 0

    # -- helpers -----------------------------------------------------------------------------------

    def body(self, type_: str) -> bool:
        return not self.catalog[type_].is_fastener

    def label(self, type_: str) -> str:
        return self.draw(st.sampled_from((type_, *self.catalog[type_].aliases)))

    def emit(self, dets: list[tuple[str, float]], what: str, kind: str = "step") -> None:
        order = self.draw(st.permutations(dets)) if dets else []
        values = []
        for type_, score in order:
            box = self.draw(st.one_of(st.none(), boxes()))
            values.append(det_value(self.label(type_), score, box))
        self.images.append({"image": f"image-{len(self.images) + 1}", "kind": kind, "detections": values})
        self.steps.append(f"{kind} {len(self.images)}: {what}")
        if kind == "step":
            self.last = None

    def render(self, asm: _Asm, shown: set[int], must_show: set[str]) -> list[tuple[str, float]]:
        """Draw one live assembly of an image showing the live assemblies ``shown``: its main (unless
        occluded) and some of its assembled body parts (all of those of a type in ``must_show``); with
        false detections on, an inserted fastener may be drawn again (a new one to pass 1)."""
        others = [a for k, a in enumerate(self.live) if k not in shown]
        visible = {t: n for t, n in asm.held.items()
                   if n > 0 and self.body(t) and not any(a.claims(t) for a in others)}
        unique = sorted(t for t in visible if not any(a.claims(t) for a in self.live if a is not asm))
        hide = asm.main not in must_show and bool(unique) and self.draw(st.booleans())
        keep = self.draw(st.sampled_from(unique)) if hide else None
        out = [] if hide else [asm.main]
        for t, n in sorted(visible.items()):
            k = n if t in must_show else self.draw(st.integers(1 if t == keep else 0, n))
            out.extend([t] * k)
        dets = [(t, self.draw(_TRUE_SCORE)) for t in out]
        for t, n in sorted(asm.held.items()):
            if self.false and n > 0 and not self.body(t) and self.draw(st.booleans()):
                for _ in range(self.draw(st.integers(1, n))):
                    dets.append((t, self.draw(_TRUE_SCORE)))
                    self.surplus.append(dets[-1])
                    self.redrawn += 1
        return dets

    # -- steps -------------------------------------------------------------------------------------

    def merge(self, chosen: set[int], new: Counter[str]) -> bool:
        """One image joining the live assemblies ``chosen`` and the new parts ``new`` into one."""
        live = self.live
        # Parts missed in an earlier image may be drawn late, as new parts beside their assembly.
        late: list[tuple[int, str]] = []
        if self.misses:
            for k in sorted(chosen):
                for t, n in sorted(live[k].missed.items()):
                    if not any(a.phantom[t] for a in live if a.claims(t)):
                        late.extend([(k, t)] * self.draw(st.integers(0, n)))
        arriving = new + Counter(t for _, t in late)
        for t in sorted(arriving):
            if not self.body(t):
                continue
            claimants = {k for k, a in enumerate(live) if a.claims(t)}
            if any(live[k].phantom[t] for k in claimants):
                new.pop(t, None)  # a false t would have to be drawn again; keep new t's for a later image
            else:
                chosen |= claimants
        if len(chosen) + new.total() + len(late) < 2 or not (chosen or any(self.body(t) for t in new)):
            return False

        inputs = [live[k].main for k in chosen] + list(new.elements()) + [t for _, t in late]
        main = max(inputs, key=lambda t: self.catalog[t].precedence)
        main_asm = next((k for k in chosen if live[k].main == main), None)

        falses: list[str] = []
        if self.false:
            rank = self.catalog[main].rank
            left = self.pool - new
            options = [t for t in self.catalog.names
                       if not self.body(t) or (self.catalog[t].rank < rank and left[t] == 0 and all(
                           k in chosen and not a.phantom[t] for k, a in enumerate(live) if a.claims(t)))]
            falses = self.draw(st.lists(st.sampled_from(options), max_size=2)) if options else []
        must_show = {t for t in (*new, *falses, *(t for _, t in late)) if self.body(t)}

        dets: list[tuple[str, float]] = []
        for k in sorted(chosen):
            dets.extend(self.render(live[k], chosen, must_show))
        dets.extend((t, self.draw(_TRUE_SCORE)) for _, t in late)
        kept: list[str] = [t for _, t in late]
        inputs_left = len(chosen) + new.total() + len(late)
        main_new = main_asm is None  # one new part of the main's type is the image's main: never missed
        missed: list[str] = []
        for t in sorted(new.elements()):
            if main_new and t == main:
                main_new = False
                dets.append((t, self.draw(_TRUE_SCORE)))
                continue
            if self.misses and inputs_left > 2 and self.draw(st.booleans()):
                inputs_left -= 1
                missed.append(t)
                continue
            kept.append(t)
            dets.append((t, self.draw(_TRUE_SCORE)))
        for t in falses:
            dets.append((t, self.draw(_FALSE_SCORE)))
            self.surplus.append(dets[-1])

        out = _Asm(main, has_units=True)
        for k in chosen:
            a = live[k]
            out.held += a.held
            out.phantom += a.phantom
            out.missed += a.missed
            if k != main_asm:
                out.held[a.main] += 1
        out.held.update(kept)  # the new main's own instance is not among them
        out.phantom.update(t for t in falses if self.body(t))
        out.missed -= Counter(t for _, t in late)
        out.missed.update(missed)
        self.live = [a for k, a in enumerate(live) if k not in chosen] + [out]
        self.pool -= new
        shown = ", ".join(live[k].main + " assembly" for k in sorted(chosen))
        self.emit(dets, f"join [{shown}] + new {sorted(new.elements())} + late {[t for _, t in late]} -> {main}; "
                        f"missed {missed}, false {falses}")
        self.last = out
        return True

    def fasten(self) -> None:
        """A fastener-only image right after an image with units: it fastens what that image built."""
        target = self.last
        fasteners = [t for t in self.pool if not self.body(t)]
        if target is None or not fasteners:
            return
        new = Counter({t: self.draw(st.integers(0, self.pool[t])) for t in fasteners})
        if not new.total():
            return
        dets: list[tuple[str, float]] = []
        missed: list[str] = []
        for t in sorted(new.elements()):
            if self.misses and self.draw(st.booleans()):
                missed.append(t)
            else:
                target.held[t] += 1
                dets.append((t, self.draw(_TRUE_SCORE)))
        if self.false and self.draw(st.booleans()):
            dets.append((self.draw(st.sampled_from(fasteners)), self.draw(_FALSE_SCORE)))
            self.surplus.append(dets[-1])
        self.pool -= new
        target.missed.update(missed)
        self.emit(dets, f"fasten the {target.main} assembly with {sorted(new.elements())}; missed {missed}")
        if dets:
            self.last = target

    def introduce(self) -> None:
        """A lone new body part alone in its image: it waits, live."""
        options = [t for t in self.pool if self.body(t) and not any(a.claims(t) for a in self.live)]
        if options:
            t = self.draw(st.sampled_from(sorted(options)))
            self.pool -= Counter([t])
            self.live.append(_Asm(t))
            self.emit([(t, self.draw(_TRUE_SCORE))], f"a lone {t}, waiting")

    def display(self) -> None:
        """One live assembly alone (a view of what was built): no unit."""
        if self.live:
            k = self.draw(st.integers(0, len(self.live) - 1))
            dets = self.render(self.live[k], {k}, set())
            self.emit(dets, f"show the {self.live[k].main} assembly")

    def parts_page(self) -> None:
        dets = self.draw(st.lists(st.sampled_from(self.catalog.names), max_size=4))
        last = self.last
        self.emit([(t, 1.0) for t in dets], "a parts page", kind="parts")
        self.last = last  # a parts page is no instruction image

    def random_step(self) -> None:
        if self.last is not None and any(not self.body(t) for t in self.pool) and self.draw(st.booleans()):
            self.fasten()
            return
        step = self.draw(st.sampled_from(("merge", "merge", "merge", "fasten", "introduce", "display",
                                          "parts", "empty")))
        if step == "merge":
            chosen = {k for k in range(len(self.live)) if self.draw(st.booleans())}
            left = sorted(self.pool.elements())
            picks = self.draw(st.lists(st.sampled_from(left), max_size=4)) if left else []
            self.merge(chosen, Counter(picks) & self.pool)
        elif step == "fasten":
            self.fasten()
        elif step == "introduce":
            self.introduce()
        elif step == "display":
            self.display()
        elif step == "parts":
            self.parts_page()
        else:
            self.emit([], "an empty image")

    def finish(self) -> None:
        """Join everything still apart in one last image."""
        if len(self.live) + self.pool.total() >= 2 and (self.pool or len(self.live) > 1):
            done = self.merge(set(range(len(self.live))), Counter(self.pool))
            assert done and not self.pool, "the last image joins everything"
        assert len(self.live) == 1 and self.live[0].has_units, self.steps


@st.composite
def true_catalog_dicts(draw: st.DrawFn) -> dict[str, Any]:
    """A catalog for a true assembly: 1-4 body types of distinct ranks, 0-2 fasteners (ranks drawn
    freely: any body outranks any fastener), 2..14 parts in all, a ``*``/``*`` rule."""
    bodies = draw(st.lists(st.sampled_from(BODY_NAMES), min_size=1, max_size=4, unique=True))
    fasteners = draw(st.lists(st.sampled_from(FASTENER_NAMES), max_size=2, unique=True))
    ranks = draw(st.permutations(range(len(bodies))))
    parts: dict[str, Any] = {}
    for name, rank in zip(bodies, ranks, strict=True):
        parts[name] = {"role": "body", "rank": rank * 2 + 1, "count": draw(st.integers(1, 3)),
                       "hand": draw(st.sampled_from(HANDS))}
    for name in fasteners:
        parts[name] = {"role": "fastener", "rank": draw(st.integers(0, 12)), "count": draw(st.integers(1, 4)),
                       "hand": draw(st.sampled_from(HANDS))}
    for name, entry in parts.items():
        if draw(st.booleans()):
            entry["aliases"] = [f"{name[0].upper()}. {name}"]
    total = sum(p["count"] for p in parts.values())
    if total < 2:
        parts[bodies[0]]["count"] = 2
    while sum(p["count"] for p in parts.values()) > 14:
        big = max(parts, key=lambda n: parts[n]["count"])
        parts[big]["count"] -= 1
    names = list(parts)
    pairs = draw(st.lists(st.tuples(st.sampled_from(("*", *names)), st.sampled_from(names)), unique=True,
                          max_size=4))
    actions = [rule(m, p, draw(st.sampled_from(MOTIONS))) for m, p in pairs]
    actions.append(rule("*", "*", "place"))
    return {"product": "true-thing", "parts": parts, "actions": actions, "regroup": draw(st.booleans())}


@st.composite
def true_manuals(draw: st.DrawFn, max_steps: int = 10, misses: bool | None = None,
                 false: bool | None = None) -> TrueManual:
    """A true assembly drawn as its manual (see :class:`_Plan` for the rules that keep it convergent)."""
    data = draw(true_catalog_dicts())
    catalog = parse_catalog(data)
    plan = _Plan(draw, catalog, draw(st.booleans()) if misses is None else misses,
                 draw(st.booleans()) if false is None else false)
    for _ in range(draw(st.integers(2, max_steps))):
        plan.random_step()
    plan.finish()
    min_score = draw(st.one_of(st.just(0.0), st.floats(0.0, 0.55)))
    surplus: Counter[str] = Counter(t for t, s in plan.surplus if s >= min_score)
    missed = plan.live[0].missed
    added = dict(missed - surplus)
    removed = dict(surplus - missed)
    document = {"source": "generated", "images": plan.images}
    manual = parse_detections(document, catalog)
    final_main = max((p for p in catalog.parts if not p.is_fastener), key=lambda p: p.rank).name
    return TrueManual(catalog, data, document, manual, min_score, added, removed, final_main, tuple(plan.steps),
                      plan.redrawn)
