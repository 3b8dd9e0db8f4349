"""Products in 3D for atsg sim: the steel rack's and the colour box's geometry, repeated steps, the large case.

Each bundled product's geometry is checked against the ATSG it is used with (every catalog type shaped, one
slot per instance, slots along the joins) and against a cell (no part colliding in its own slot, every loose
part on a tray); the examples' geometry.yaml is what the product writes; a slow test runs the steel rack
through atsg plan, atsg sim and atsg sim --verify.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

pytest.importorskip("mujoco")

import atsg
from atsg.cli import app
from atsg.plan.cell import parse_cell
from atsg.sim.assign import assign
from atsg.sim.cellmodel import prepare
from atsg.sim.from_product import geometry_files, product_geometry
from atsg.sim.geometry import Geometry, parse_geometry
from atsg.sim.scene import parse_scene
from atsg.synth import read_product, synthesize, truth_manual
from atsg.synth.scene import play

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ("steel-rack", "color-box")  # the paper's hand-made examples, now with a 3D description
PRODUCTS = (*EXAMPLES, "tall-rack", "side-table", "stool", "bookshelf")


@cache
def true_atsg(name: str) -> atsg.Atsg:
    m = synthesize(read_product(name), seed=0, dpi=40)
    graph = atsg.build(m.catalog, truth_manual(m))
    assert graph.consistent
    return graph


def example(name: str) -> tuple[atsg.Atsg, Geometry]:
    base = ROOT / "examples" / name
    catalog = atsg.load_catalog(base / "catalog.yaml")
    graph = atsg.build(catalog, atsg.load_detections(base / "detections.json", catalog))

    return graph, parse_geometry(yaml.safe_load((base / "geometry.yaml").read_text()), lambda p: vertices(base / p))


def vertices(path: Path) -> tuple[tuple[float, float, float], ...]:
    rows = [line.split() for line in path.read_text().splitlines()]
    return tuple((float(r[1]), float(r[2]), float(r[3])) for r in rows if r and r[0] == "v")


def _slot_counts(geometry: Geometry) -> dict[str, int]:
    out: dict[str, int] = {}
    for s in geometry.slots:
        out[s.type] = out.get(s.type, 0) + 1
    return out


@pytest.mark.parametrize("name", EXAMPLES)
def test_the_examples_products_play_their_manuals_units_and_counts(name: str) -> None:
    """The product's steps are the example's: the same units in order, the catalog's types and counts."""
    base = ROOT / "examples" / name
    catalog = atsg.load_catalog(base / "catalog.yaml")
    graph = atsg.build(catalog, atsg.load_detections(base / "detections.json", catalog))
    played = play(read_product(name))
    assert [u for sc in played.steps for u in sc.units] == [(u.motion, u.main, u.part) for u in graph.units]
    assert {(p.name, p.count, p.rank, p.hand) for p in played.catalog.parts} == \
        {(p.name, p.count, p.rank, p.hand) for p in catalog.parts}


@pytest.mark.parametrize("name", EXAMPLES)
def test_the_examples_geometry_is_what_their_product_writes(name: str) -> None:
    files = geometry_files(read_product(name))
    base = ROOT / "examples" / name
    assert (base / "geometry.yaml").read_text() == files["geometry.yaml"]
    meshes = {p.relative_to(base).as_posix() for p in (base / "meshes").glob("*.obj")}
    assert meshes == {k for k in files if k != "geometry.yaml"}
    for k in meshes:
        assert (base / k).read_text() == files[k]


@pytest.mark.parametrize("name", PRODUCTS)
def test_a_products_geometry_fits_its_atsg_and_the_cells(name: str) -> None:
    """Every catalog type shaped, one slot per instance, every join along a slot's parent, and in both
    bundled cells nothing colliding in its own slot and every loose part on a tray (prepare raises else)."""
    graph, geometry = example(name) if name in EXAMPLES else (true_atsg(name), product_geometry(read_product(name))[0])
    kinds = {**{u.main_root: u.main for u in graph.units}, **{u.part_root: u.part for u in graph.units}}
    instances: dict[str, int] = {}
    for kind in kinds.values():
        instances[kind] = instances.get(kind, 0) + 1
    assert _slot_counts(geometry) == instances
    assigned = assign(graph, geometry)
    assert assigned.mismatched == ()
    for u in graph.units:
        assert geometry.slot(assigned.slots[u.part_root]).parent == assigned.slots[u.main_root]
    for cell_name in ("dual-arm", "single-arm"):
        raw = yaml.safe_load((ROOT / "cells" / f"{cell_name}.yaml").read_text())
        cell = parse_cell(raw)
        prep = prepare(graph, cell, parse_scene(cell, raw["scene"]), geometry)
        assert set(prep.layout.starts) | set(prep.layout.stations) == {s.id for s in geometry.slots}


def test_the_steel_racks_scale_fits_its_longest_loose_part_on_a_tray() -> None:
    """The posts lie along x on a tray as they are joined (the rack on its back): the scale keeps them
    within 0.19 m, below the 0.22 m the product's extent alone would allow."""
    geometry, _ = product_geometry(read_product("steel-rack"))
    lo, hi = geometry.extent("post")
    assert geometry.scale == 0.16 and float((hi - lo).max()) <= 0.19


def test_synth_writes_geometry_for_a_product_with_repeated_steps(tmp_path: Path) -> None:
    """The side table's "2x" step puts two legs on one side, then two on the other: four leg slots, the
    second pair turned a half turn about the top's axis, every instance of the truth's ATSG in a slot."""
    out = tmp_path / "m"
    result = CliRunner().invoke(app, ["synth", "side-table", "--out", str(out), "--dpi", "50"])
    assert result.exit_code == 0, result.output
    data = yaml.safe_load((out / "geometry.yaml").read_text())
    geometry = parse_geometry(data, lambda name: vertices(out / name))
    catalog = atsg.load_catalog(out / "catalog.yaml")
    assert _slot_counts(geometry) == {p.name: p.count for p in catalog.parts}
    legs = {s.id: np.array(s.pos) for s in geometry.slots if s.type == "leg"}
    assert len(legs) == 4
    assert np.allclose(legs["leg.2"], -legs["leg.0"]) and np.allclose(legs["leg.3"], -legs["leg.1"])
    graph = atsg.build(catalog, atsg.load_detections(out / "truth-detections.json", catalog))
    assert any(u.origin.value == "repeated" for u in graph.units)
    assert assign(graph, geometry).mismatched == ()


@pytest.mark.slow
def test_the_steel_rack_is_planned_simulated_and_verified(tmp_path: Path) -> None:
    base = ROOT / "examples" / "steel-rack"
    plan_dir = tmp_path / "plan"
    runner = CliRunner()
    built = runner.invoke(app, ["build", "--catalog", str(base / "catalog.yaml"), "--detections",
                                str(base / "detections.json"), "--out", str(plan_dir), "--no-render"])
    assert built.exit_code == 0, built.output
    # the dual-arm cell: with its bolts driven along their axis, the single-arm run stops at a pick (README)
    planned = runner.invoke(app, ["plan", str(plan_dir / "atsg.json"), "--cell", "dual-arm", "--scheduler", "list",
                                  "--out", str(plan_dir)])
    assert planned.exit_code == 0, planned.output
    out = tmp_path / "sim"
    ran = runner.invoke(app, ["sim", str(plan_dir), "--geometry", str(base / "geometry.yaml"), "--out", str(out),
                              "--no-video"])
    assert ran.exit_code == 0, ran.output
    value = json.loads((out / "sim.json").read_text())
    assert value["metrics"]["verified"] is True and value["metrics"]["max_position_error_mm"] <= 1.0
    assert {p["slot"] for p in value["parts"]} == {s["id"] for s in yaml.safe_load(
        (base / "geometry.yaml").read_text())["slots"]}
    again = runner.invoke(app, ["sim", "--verify", str(out)])
    assert again.exit_code == 0, again.output


def test_a_ring_is_collided_as_sectors_that_leave_its_hole_free() -> None:
    """One hull of a torus would be a solid disc: the stool's legs, which pass through its foot ring, would
    collide with it wherever it is along them. Each sector's box stays off the ring's axis."""
    from atsg.sim.from_product import sectors
    from atsg.synth.shapes import torus

    mesh = torus(radius=140, thickness=14)[0][0]
    pieces = sectors(mesh.vertices)
    assert len(pieces) == 12
    assert sum(len(p) for p in pieces) >= len(mesh.vertices)  # every vertex in a sector (the edges in two)
    for p in pieces:
        lo, hi = p.min(axis=0), p.max(axis=0)
        assert not (lo[0] <= 0 <= hi[0] and lo[1] <= 0 <= hi[1])
    geometry, _ = product_geometry(read_product("stool"))
    assert len(geometry.parts["ring"]) == 12
