"""``atsg sim`` on real plans: motions planned, planning time, retries, verifier, pose error, real-time factor.

    .venv/bin/python benchmarks/sim.py                          # every case
    .venv/bin/python benchmarks/sim.py --cases chair-dual stool-dual
    .venv/bin/python benchmarks/sim.py --cases chair-dual chair-single --compare   # before/after, one run

Cases: the paper's three examples, each from its catalog and detections with the geometry.yaml beside
them (the chair's from the office-chair product, the steel rack's and the colour box's from theirs), on
the dual-arm and the single-arm cell; and generated products (ATSG from their true detections, geometry
from their 3D description): the stool, the bookshelf, the side table (a repeated "2x" step) and the tall
rack (61 units, the large case). Each case is planned (``list`` scheduler),
simulated and verified in-process; as the machine is shared, one collision query of the case's cell is
timed in the same run and the median planning time is also given in those queries. Targets (issue 12):
>= 95% of motions at the first try, median motion <= 50 ms, the chair in <= 60 s, pose error <= 1 mm,
executed makespan within 10% of the scheduled one, physics >= 5x real time. ``--compare`` runs each case
also as the executor was before (``Runner(line_first=False, reclaim=False)``: no straight joint segment
tried before RRT-Connect, every overrun shifting all that follows), so before and after share one run.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]

import atsg  # noqa: E402
from atsg.errors import AtsgError  # noqa: E402
from atsg.plan import Options, problem, schedule  # noqa: E402
from atsg.plan.cell import parse_cell  # noqa: E402
from atsg.sim.cellmodel import prepare  # noqa: E402
from atsg.sim.execute import Runner, UnreachableError  # noqa: E402
from atsg.sim.from_product import product_geometry  # noqa: E402
from atsg.sim.geometry import Geometry, parse_geometry  # noqa: E402
from atsg.sim.physics import simulate  # noqa: E402
from atsg.sim.scene import parse_scene  # noqa: E402
from atsg.sim.sim_json import record  # noqa: E402
from atsg.sim.verify import verify  # noqa: E402
from atsg.sim.world import State, World  # noqa: E402


def _example(name: str, detections: str = "detections.json") -> Callable[[], tuple[atsg.Atsg, Geometry]]:
    def load() -> tuple[atsg.Atsg, Geometry]:
        base = ROOT / "examples" / name
        catalog = atsg.load_catalog(base / "catalog.yaml")
        graph = atsg.build(catalog, atsg.load_detections(base / detections, catalog))

        def mesh(path: str) -> tuple[tuple[float, float, float], ...]:
            rows = [line.split() for line in (base / path).read_text().splitlines()]
            return tuple((float(r[1]), float(r[2]), float(r[3])) for r in rows if r and r[0] == "v")

        return graph, parse_geometry(yaml.safe_load((base / "geometry.yaml").read_text()), mesh)

    return load


def _generated(name: str) -> Callable[[], tuple[atsg.Atsg, Geometry]]:
    def load() -> tuple[atsg.Atsg, Geometry]:
        from atsg.synth import read_product, synthesize, truth_manual

        product = read_product(name)
        m = synthesize(product, seed=0, dpi=60)
        graph = atsg.build(m.catalog, truth_manual(m))
        return graph, product_geometry(product)[0]

    return load


_chair = _example("office-chair", "detections-yolo.json")
CASES: dict[str, tuple[Callable[[], tuple[atsg.Atsg, Geometry]], str]] = {
    "chair-dual": (_chair, "dual-arm"),
    "chair-single": (_chair, "single-arm"),
    "steel-rack-dual": (_example("steel-rack"), "dual-arm"),
    "steel-rack-single": (_example("steel-rack"), "single-arm"),
    "color-box-dual": (_example("color-box"), "dual-arm"),
    "color-box-single": (_example("color-box"), "single-arm"),
    "stool-dual": (_generated("stool"), "dual-arm"),
    "bookshelf-dual": (_generated("bookshelf"), "dual-arm"),
    "side-table-dual": (_generated("side-table"), "dual-arm"),
    "tall-rack-dual": (_generated("tall-rack"), "dual-arm"),
    "tall-rack-single": (_generated("tall-rack"), "single-arm"),
}


def _query_time(prep: Any) -> float:
    """Seconds per collision query of one arm in this cell (the baseline)."""
    world = World(prep.xml, prep.geometry, prep.cell.arm_names)
    arm = prep.scene.arms[0]
    q = {a.name: np.array(a.home) for a in prep.scene.arms}
    tools = {a.name: a.start_tool for a in prep.cell.arms}
    moving = world.mask([f"arm/{arm.name}/"])
    state = State(q, tools, prep.starts)
    t = time.perf_counter()
    for _ in range(300):
        world.collisions(state, moving)
    return (time.perf_counter() - t) / 300


def run_case(name: str, new: bool = True) -> dict[str, Any]:
    load, cell_name = CASES[name]
    graph, geometry = load()
    raw = yaml.safe_load((ROOT / "cells" / f"{cell_name}.yaml").read_text())
    cell = parse_cell(raw)
    plan = schedule(problem(graph, cell), "list", Options())
    t0 = time.perf_counter()
    prep = prepare(graph, cell, parse_scene(cell, raw["scene"]), geometry, plan)
    try:
        traj = Runner(graph, plan, prep, line_first=new, reclaim=new).run()
    except UnreachableError as exc:
        return {"case": name, "units": len(graph.units), "result": f"unreachable: {exc.message}",
                "wall": round(time.perf_counter() - t0, 1), "load": round(os.getloadavg()[0], 1)}
    t1 = time.perf_counter()
    executed = simulate(prep, traj)
    t2 = time.perf_counter()
    value = json.loads(json.dumps(record(prep, plan, traj, executed, "rrtconnect")))
    verdict = verify(prep, plan, value)
    t3 = time.perf_counter()
    m = value["metrics"]
    query = _query_time(prep)
    return {"case": name, "cell": cell_name, "executor": "new" if new else "before", "units": len(graph.units),
            "motions": m["motions"],
            "first_try": f"{m['motions_first_try'] / max(1, m['motions']):.0%}",
            "median_ms": round(m["planning_time_median"] * 1000), "p90_ms": round(m["planning_time_p90"] * 1000),
            "median_in_queries": round(m["planning_time_median"] / query),
            "planning_total_s": round(sum(x["planning_time"] for x in value["motions"]), 1),
            "retries": sum(x["retries"] for x in value["motions"]), "verified": verdict.ok,
            "violation": verdict.violations[0] if verdict.violations else "",
            "error_mm": m["max_position_error_mm"], "error_deg": m["max_angle_error_deg"],
            "physics_x": m["physics_real_time_factor"], "scheduled": m["scheduled_makespan"],
            "executed": m["executed_makespan"],
            "over": f"{m['executed_makespan'] / m['scheduled_makespan'] - 1:+.0%}",
            "plan_s": round(t1 - t0, 1), "physics_s": round(t2 - t1, 1), "verify_s": round(t3 - t2, 1),
            "load": round(os.getloadavg()[0], 1)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    parser.add_argument("--compare", action="store_true",
                        help="run each case also as before (no straight joint segment first, no slack reclaimed)")
    args = parser.parse_args(argv)
    rows = []
    for case in args.cases:
        for new in ((False, True) if args.compare else (True,)):
            try:
                rows.append(run_case(case, new))
            except AtsgError as exc:  # a cell that lacks what the product needs, say
                rows.append({"case": case, "result": f"not run: {exc}"})
    for row in rows:
        print(" | ".join(f"{k}={v}" for k, v in row.items()))
    return 0 if all(r.get("verified", False) or "result" in r for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
