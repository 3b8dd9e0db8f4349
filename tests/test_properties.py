"""Property tests of the builder (issue 2, "Tests"): random and generated manuals against the spec.

1. Random catalogs and detection sequences never raise anything but an ``AtsgError``.
2. A consistent result is a tree ending in one product holding every catalog part ``count`` times.
3. Per-image statistics add up to the entire ones the way the spec says, consistent or not.
4. True assemblies drawn as a manual (occlusion, misses, false detections) converge to their parts.
5. ``atsg.json`` and the detections format round-trip, and the dump validates against the schema.
"""

from __future__ import annotations

import json
import os
import re
from collections import Counter
from functools import cache
from typing import Any

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from jsonschema import Draft202012Validator

import atsg
from atsg.catalog import Catalog, parse_catalog
from atsg.errors import AtsgError, CatalogError
from atsg.io import atsg_json
from atsg.io import detections as detections_io
from atsg.io.detections import dump_detections, parse_detections
from atsg.method.pass1 import read_images
from atsg.model import Atsg, CorrectionKind, Fate, Manual, NodeKind, Unit, UnitOrigin, counts, total

from .repeated_manuals import RepeatedManual, repeated_manuals
from .strategies import catalog_dicts, catalogs, detection_documents, mangled_documents, manuals, min_scores, noisy
from .true_manuals import TrueManual, true_manuals

# ATSG_PROPERTY_SCALE=20 multiplies the examples for a deep search (the default keeps the file fast).
SCALE = int(os.environ.get("ATSG_PROPERTY_SCALE", "1"))
QUICK = settings(max_examples=120 * SCALE, deadline=None, suppress_health_check=[HealthCheck.too_slow])
THOROUGH = settings(max_examples=250 * SCALE, deadline=None, suppress_health_check=[HealthCheck.too_slow])
LIGHT = settings(max_examples=50 * SCALE, deadline=None, suppress_health_check=[HealthCheck.too_slow])  # jsonschema


@cache
def _validator() -> Draft202012Validator:
    return Draft202012Validator(atsg_json.schema())


def build_or_our_error(catalog: Catalog, manual: Manual, min_score: float = 0.0) -> Atsg | None:
    """Build; return None for one of our own errors, let anything else (a bug) through."""
    try:
        return atsg.build(catalog, manual, min_score=min_score)
    except AtsgError:
        return None


# --- the checks -----------------------------------------------------------------------------------


def check_stats(g: Atsg) -> None:
    """Property 3: the per-image rows and the entire row agree the way the spec says."""
    rows = g.stats.images
    assert [r.image for r in rows] == list(range(1, len(g.images) + 1))
    by_image: dict[int, list[Unit]] = {}
    for u in g.units:
        assert 1 <= u.image <= len(rows), u
        by_image.setdefault(u.image, []).append(u)
    for r in rows:
        mine = by_image.get(r.image, [])
        t = r.totals
        assert t.motion_nodes == len(mine)
        assert t.object_nodes == len({n for u in mine for n in (u.main_input, u.part_input, u.output)})
        assert t.hand_nodes == len(mine) + len({u.holding_node for u in mine})
        assert (t.part_info_added, t.part_info_removed) == (total(r.added_parts), total(r.removed_parts))
        assert (t.count_added, t.count_removed) == (total(r.count_added_parts), total(r.count_removed_parts))
        # Removed = the step-2 matches plus the matched mains of present assemblies idle in this image.
        took_part = {u.main_root for u in mine} | {u.part_root for u in mine}
        record = g.images[r.image - 1]
        step2 = sum(d.fate is Fate.INCORPORATED for d in record.detections)
        idle = sum(d.fate is Fate.PRESENT and d.instance not in took_part for d in record.detections)
        assert t.part_info_removed == step2 + idle, (r, record)
    e = g.stats.entire
    kinds = Counter(n.kind for n in g.nodes)
    assert e.motion_nodes == sum(r.totals.motion_nodes for r in rows) == len(g.units) == kinds[NodeKind.MOTION]
    assert e.object_nodes == kinds[NodeKind.OBJECT] <= sum(r.totals.object_nodes for r in rows)
    assert e.hand_nodes == kinds[NodeKind.HAND] <= sum(r.totals.hand_nodes for r in rows)
    for key in ("part_info_added", "part_info_removed", "count_added", "count_removed"):
        assert getattr(e, key) == sum(getattr(r.totals, key) for r in rows), key
    fixes = Counter(c.kind for c in g.corrections)
    assert e.count_removed == fixes[CorrectionKind.REMOVED]
    assert e.count_added == fixes[CorrectionKind.ADDED] == sum(u.origin is UnitOrigin.COUNT_ADDED for u in g.units)


def check_tree(g: Atsg, catalog: Catalog) -> None:
    """Property 2: a consistent ATSG is one tree of binary units ending in the catalog's product."""
    want = counts({p.name: p.count for p in catalog.parts})
    parts = total(want)
    assert g.final is not None and g.final.parts == want
    ids = [n.id for n in g.nodes]
    assert len(set(ids)) == len(ids)
    kind = {n.id: n.kind for n in g.nodes}
    assert all(s in kind and t in kind for s, t in g.edges)
    for u in g.units:
        assert u.main_input != u.part_input, u
        assert kind[u.main_input] is kind[u.part_input] is kind[u.output] is NodeKind.OBJECT
    graph = atsg.to_networkx(g)
    assert nx.is_directed_acyclic_graph(graph) and nx.is_weakly_connected(graph)

    objects = [n for n in g.nodes if n.kind is NodeKind.OBJECT]
    motions = [n for n in g.nodes if n.kind is NodeKind.MOTION]
    hands = [n for n in g.nodes if n.kind is NodeKind.HAND]
    assert len(objects) == 2 * parts - 1
    assert len(motions) == len(g.units) == parts - 1
    assert len(hands) == len(g.units) + len({u.holding_node for u in g.units})
    for m in motions:
        ins = Counter(kind[x] for x in graph.predecessors(m.id))
        outs = [kind[x] for x in graph.successors(m.id)]
        assert ins == Counter({NodeKind.OBJECT: 2, NodeKind.HAND: 2}) and outs == [NodeKind.OBJECT], m
    for h in hands:
        assert graph.in_degree(h.id) == 0 and graph.out_degree(h.id) >= 1
    ends = [o for o in objects if graph.out_degree(o.id) == 0]
    assert len(ends) == 1, "every object node but the final output is consumed by exactly one motion"
    assert all(graph.out_degree(o.id) == 1 for o in objects if o is not ends[0])
    assert all(graph.in_degree(o.id) <= 1 for o in objects)
    end = ends[0]
    assert end.name == g.final.main and Counter(dict(end.parts)) + Counter([end.name]) == Counter(dict(want))
    leaves = Counter(o.name for o in objects if graph.in_degree(o.id) == 0)
    assert leaves == Counter(dict(want))


def check_reading(g: Atsg, manual: Manual, min_score: float) -> None:
    """Only step images take part, numbered from 1; detections below ``min_score`` are dropped first."""
    steps = manual.steps
    assert len(g.images) == len(steps) == len(g.stats.images)
    for record, image in zip(g.images, steps, strict=True):
        kept = [d.label for d in image.detections if d.score >= min_score or min_score <= 0]
        assert [d.label for d in record.detections] == kept
        assert record.below_min_score == len(image.detections) - len(kept)
        assert [d.position for d in record.detections] == list(range(len(kept)))


def copy_numbers(units: tuple[Unit, ...]) -> list[int]:
    """Which copy of its image's step each unit belongs to: k for "copy k of N" (a repeated step), 1 for
    the image as drawn, and a count-added or regrouped unit that of the unit it follows (it is moved after
    the last unit of its type there, which may be a copy's)."""
    out: list[int] = []
    for u in units:
        if u.origin is UnitOrigin.REPEATED:
            found = re.match(r"copy (\d+) of (\d+) of image (\d+)", u.provenance)
            assert found is not None and int(found[3]) == u.image, u
            out.append(int(found[1]))
        else:
            moved = u.origin in (UnitOrigin.COUNT_ADDED, UnitOrigin.REGROUPED)
            out.append(out[-1] if moved and out and units[len(out) - 1].image == u.image else 1)
    return out


def check_units(g: Atsg, catalog: Catalog) -> None:
    """Units run in image order; each image's units form one chain on one main (each copy of a repeated
    step its own chain); motions and hands come
    from the catalog; detected units join bodies by rank, high to low, then fasteners; every count-added
    unit follows the last unit joining its type, or ends the product when none does."""
    inst = {s.id: s for s in g.instances}
    images = [u.image for u in g.units]
    assert images == sorted(images), "execution order is image order"
    names = {n.id: n.name for n in g.nodes}
    copies = copy_numbers(g.units)
    for k, u in enumerate(g.units):
        assert u.motion == catalog.motion(u.main, u.part)
        assert u.hand == names[u.hand_node] == catalog[u.part].hand
        assert names[u.holding_node] == catalog[inst[u.main_root].type].hand
        assert (u.main, u.part) == (inst[u.main_root].type, inst[u.part_root].type)
        assert (u.origin is UnitOrigin.COUNT_ADDED) == (inst[u.part_root].origin is UnitOrigin.COUNT_ADDED)
        if u.origin is UnitOrigin.REPEATED:
            assert UnitOrigin.REPEATED in (inst[u.main_root].origin, inst[u.part_root].origin), u
            assert u.provenance.startswith(f"copy {copies[k]} of "), u
        if k and g.units[k - 1].image == u.image and copies[k - 1] == copies[k]:
            prev = g.units[k - 1]
            assert u.main_root == prev.main_root and u.main_input == prev.output, (prev, u)
    for i, c in sorted(set(zip(images, copies, strict=True))):
        read = [u for u, n in zip(g.units, copies, strict=True)
                if u.image == i and n == c and u.origin is not UnitOrigin.COUNT_ADDED]
        kinds = [catalog[u.part].is_fastener for u in read]
        assert kinds == sorted(kinds), f"image {i}: body parts join before fasteners"
        ranks = [catalog[u.part].rank for u in read if not catalog[u.part].is_fastener]
        assert ranks == sorted(ranks, reverse=True), f"image {i}: body parts join by rank, high to low"
    read_units = [u for u in g.units if u.origin is not UnitOrigin.COUNT_ADDED]
    for k, u in enumerate(g.units):
        if u.origin is not UnitOrigin.COUNT_ADDED:
            continue
        j = k - 1
        while j >= 0 and g.units[j].origin is UnitOrigin.COUNT_ADDED and g.units[j].part == u.part:
            j -= 1
        joining = [x for x in read_units if x.part == u.part]
        if joining:
            assert g.units[j] is joining[-1], f"count-added {u.part} follows the last unit joining it"
            assert (u.image, u.main_root) == (joining[-1].image, joining[-1].main_root)
        else:
            assert all(x.origin is UnitOrigin.COUNT_ADDED for x in g.units[k:]), "added onto the final product"
            assert (u.image, u.main_root) == (read_units[-1].image, read_units[-1].main_root)
            assert any(u.part in w and "never seen" in w for w in g.warnings)


def check_added(g: Atsg) -> None:
    """Part information "Added" in image i: what the present assemblies hold after the units before image
    i, minus the detections standing for it (step-2 matches, parts regrouped out of image i)."""
    inst = {s.id: s for s in g.instances}
    moved = Counter((u.main_root, u.part, inst[u.part_root].image) for u in g.units
                    if u.origin is UnitOrigin.REGROUPED)
    held: dict[int, Counter[str]] = {}
    for record, row in zip(g.images, g.stats.images, strict=True):
        i = record.image
        present = {d.instance for d in record.detections if d.fate is not Fate.NEW}
        standing = Counter((d.instance, d.label) for d in record.detections if d.fate is Fate.INCORPORATED)
        standing.update({(r, t): n for (r, t, img), n in moved.items() if img == i})
        added: Counter[str] = Counter()
        for r in present:
            for t, n in held.get(r, Counter()).items():
                added[t] += max(0, n - standing[(r, t)])
        assert Counter(dict(row.added_parts)) == +added, (i, row, record)
        for u in g.units:
            if u.image == i:
                sub = held.pop(u.main_root, Counter()) + held.pop(u.part_root, Counter())
                sub[u.part] += 1
                held[u.main_root] = sub


def check_removal_order(g: Atsg, roots: set[int]) -> None:
    """An excess instance goes lowest score first, then latest image, then last detection; only instances
    that root no chain go. ``roots`` are the chain roots of pass 1: a root whose every unit pass 2
    removed is a lone leaf in the final units, but it was protected when the removal was decided."""
    inst = {s.id: s for s in g.instances}

    def key(i: int) -> tuple[float, int, int]:
        s = inst[i]
        return (s.score, -s.image, -s.position)

    leaves = [u.part_root for u in g.units if u.part_root not in roots and u.origin is not UnitOrigin.COUNT_ADDED]
    for c in g.corrections:
        if c.kind is CorrectionKind.REMOVED:
            assert c.instance not in roots and all(u.part_root != c.instance for u in g.units)
            kept = [x for x in leaves if inst[x].type == c.type]
            assert all(key(c.instance) <= key(x) for x in kept), (c, [inst[x] for x in kept])


def check_round_trip(g: Atsg) -> None:
    """Property 5: atsg.json reads back equal and validates against its schema."""
    value = json.loads(atsg_json.dumps(g))
    _validator().validate(value)
    assert atsg_json.load(value) == g


def check_any(g: Atsg, catalog: Catalog, manual: Manual, min_score: float) -> None:
    check_reading(g, manual, min_score)
    check_stats(g)
    check_units(g, catalog)
    if g.consistent:
        check_tree(g, catalog)


# --- 1-3: random input ----------------------------------------------------------------------------


@pytest.mark.slow
@QUICK
@given(catalog_dicts(faulty=True))
def test_random_catalog_values_parse_or_raise_catalog_error(data: dict[str, Any]) -> None:
    try:
        catalog = parse_catalog(data)
    except CatalogError as exc:
        assert "\n" not in str(exc)
        return
    assert set(catalog.names) == set(data["parts"])


@pytest.mark.slow
@THOROUGH
@given(st.data(), catalogs(), min_scores)
def test_random_manuals_raise_only_our_errors(data: st.DataObject, catalog: Catalog, min_score: float) -> None:
    manual = data.draw(manuals(catalog))
    g = build_or_our_error(catalog, manual, min_score)
    if g is not None:
        check_any(g, catalog, manual, min_score)


@pytest.mark.slow
@QUICK
@given(st.data(), catalogs(), min_scores)
def test_random_detection_files_raise_only_our_errors(data: st.DataObject, catalog: Catalog,
                                                      min_score: float) -> None:
    document = data.draw(detection_documents(catalog, unknown=True))
    try:
        manual = parse_detections(document, catalog)
    except AtsgError:
        return
    g = build_or_our_error(catalog, manual, min_score)
    if g is not None:
        check_any(g, catalog, manual, min_score)


@pytest.mark.slow
@THOROUGH
@given(st.data(), catalogs())
def test_the_one_pass_reading_of_detections_agrees_with_the_models(data: st.DataObject, catalog: Catalog) -> None:
    """The one-pass reader (``_well_formed``) takes only documents the models take, and makes the same
    manual from them; everything else it leaves to the models."""
    document = data.draw(mangled_documents(catalog))
    fast = detections_io._well_formed(document, catalog)
    try:
        judged = detections_io._by_models(document, catalog)
    except AtsgError:
        assert fast is None
        return
    assert fast is None or fast == judged


@pytest.mark.slow
@THOROUGH
@given(st.data(), true_manuals(), min_scores)
def test_noisy_true_manuals_raise_only_our_errors(data: st.DataObject, truth: TrueManual, min_score: float) -> None:
    manual = data.draw(noisy(truth.manual, truth.catalog))
    g = build_or_our_error(truth.catalog, manual, min_score)
    assert g is not None, "the catalog has a '*' rule and the manual has a step image"
    check_any(g, truth.catalog, manual, min_score)


def test_the_reference_examples_pass_the_checks() -> None:
    from . import corpus

    for name in ("office-chair", "office-chair-undetected"):
        catalog, manual = corpus.load(name)
        g = corpus.built(name)
        assert g.consistent
        check_any(g, catalog, manual, 0.0)
        check_added(g)
        check_round_trip(g)


# --- 4: true assemblies converge ------------------------------------------------------------------


def _count_fixes(g: Atsg) -> list[Any]:
    """The corrections of pass 2 (regrouping in pass 1 is the method reading a late-drawn part)."""
    return [c for c in g.corrections if c.kind is not CorrectionKind.REGROUPED]


@pytest.mark.slow
@THOROUGH
@given(true_manuals())
def test_true_manuals_converge_to_their_parts(truth: TrueManual) -> None:
    g = atsg.build(truth.catalog, truth.manual, min_score=truth.min_score)
    assert g.consistent, (g.warnings, truth.steps)
    check_any(g, truth.catalog, truth.manual, truth.min_score)
    if not any(c.kind is CorrectionKind.REMOVED for c in g.corrections):
        check_added(g)
    pass1_roots = {j.main_root for j in read_images(truth.catalog, truth.manual.above(truth.min_score)).joins}
    check_removal_order(g, pass1_roots)
    assert g.final is not None and g.final.main == truth.final_main
    added: Counter[str] = Counter()
    removed: Counter[str] = Counter()
    for r in g.stats.images:
        added.update(dict(r.count_added_parts))
        removed.update(dict(r.count_removed_parts))
    assert (dict(added), dict(removed)) == (truth.added, truth.removed), truth.steps
    assert not any(c.kind is CorrectionKind.DROPPED for c in g.corrections), g.warnings
    if truth.clean:
        assert not _count_fixes(g) and not g.warnings, (g.corrections, truth.steps)


@pytest.mark.slow
@THOROUGH
@given(repeated_manuals())
def test_repeated_steps_still_converge_to_the_catalog_parts(truth: RepeatedManual) -> None:
    """A product whose steps are marked "Nx" (cases a, b, c) is one tree ending in one product that holds
    every catalog part exactly its count after pass 2; without planted faults nothing is corrected."""
    g = atsg.build(truth.catalog, truth.manual)
    assert g.consistent, (g.warnings, truth.manual)
    check_any(g, truth.catalog, truth.manual, 0.0)
    check_tree(g, truth.catalog)
    check_added(g)
    check_removal_order(g, {u.main_root for u in read_images(truth.catalog, truth.manual).joins})
    repeats = sum(u.origin is UnitOrigin.REPEATED for u in g.units)
    assert repeats >= sum((im.repeat - 1) for im in truth.manual.images), "every mark made copies"
    if not truth.faults:
        assert not g.corrections, g.corrections
        # Each of the N sub-assemblies was built alike, and each took the case-b step once.
        held: dict[int, Counter[str]] = {}
        for u in g.units:
            if u.main == "frame":
                held.setdefault(u.main_root, Counter())[u.part] += 1
        assert len(held) == truth.manual.images[0].repeat
        assert len({tuple(sorted(c.items())) for c in held.values()}) == 1, held


@pytest.mark.slow
@QUICK
@given(true_manuals(misses=False, false=False))
def test_clean_true_manuals_need_no_correction(truth: TrueManual) -> None:
    g = atsg.build(truth.catalog, truth.manual)
    assert g.consistent and not _count_fixes(g) and not g.warnings, (g.warnings, truth.steps)
    assert all(u.origin is not UnitOrigin.COUNT_ADDED for u in g.units)


# --- 5: round trips -------------------------------------------------------------------------------


@pytest.mark.slow
@LIGHT
@given(st.data(), catalogs(star=True), min_scores)
def test_atsg_json_round_trips_random_graphs(data: st.DataObject, catalog: Catalog, min_score: float) -> None:
    g = build_or_our_error(catalog, data.draw(manuals(catalog)), min_score)
    if g is not None:
        check_round_trip(g)


@pytest.mark.slow
@LIGHT
@given(true_manuals())
def test_atsg_json_round_trips_true_graphs(truth: TrueManual) -> None:
    check_round_trip(atsg.build(truth.catalog, truth.manual, min_score=truth.min_score))


@pytest.mark.slow
@QUICK
@given(st.data(), catalogs())
def test_detections_round_trip(data: st.DataObject, catalog: Catalog) -> None:
    manual = data.draw(manuals(catalog))
    assert parse_detections(json.loads(json.dumps(dump_detections(manual))), catalog) == manual
    assert parse_detections(dump_detections(manual), catalog) == manual


@pytest.mark.slow
@QUICK
@given(true_manuals())
def test_detections_round_trip_through_aliases(truth: TrueManual) -> None:
    dumped = dump_detections(truth.manual)
    assert parse_detections(dumped, truth.catalog) == truth.manual
    names = [[d if isinstance(d, str) else d["label"] for d in im["detections"]] for im in dumped["images"]]
    assert names == [[truth.catalog.resolve(d if isinstance(d, str) else d["label"]) for d in im["detections"]]
                     for im in truth.document["images"]]
    assert [im.kind for im in truth.manual.images] == [im["kind"] for im in truth.document["images"]]


@pytest.mark.parametrize("name", ["office-chair", "office-chair-undetected"])
def test_detections_round_trip_the_reference(name: str) -> None:
    from . import corpus

    catalog, manual = corpus.load(name)
    assert parse_detections(dump_detections(manual), catalog) == Manual(manual.images, manual.source)
