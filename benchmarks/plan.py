"""How well and how fast the schedulers plan: sequential vs list vs cpsat on the dual-arm cell.

    .venv/bin/python benchmarks/plan.py                       # examples + generated manuals of 20..100,000 units
    .venv/bin/python benchmarks/plan.py --sizes 20 60 1000 --time-limit 5
    .venv/bin/python benchmarks/plan.py --no-generated        # the bundled examples only

For every bundled example (``examples/*/`` with a ``catalog.yaml`` and ``detections*.json``, built with
``atsg.build``) and for generated manuals, it prints one Markdown table row: units, the lower bound
max(critical path, total work / arms), then per scheduler the makespan, its ratio to the bound, the tool
changes (all arms) and the time the scheduler took (cpsat also says whether it proved the optimum). Every
plan is checked by the validator. Then the single-arm vs dual-arm makespan of every example: the paper's
parallelism claim as a number. Generated manuals: 20 and 60 units are small modular products made here;
larger ones come from ``benchmarks/synth_manuals.py`` (about ten units per image), planned on the dual-arm
cell with the extra tools and motions those manuals use. cpsat runs up to its size limit (400 tasks).
Targets (issue 4): cpsat proves the optimum in under 10 s on every example of up to 60 units; list is within
10% of the lower bound on the generated manuals and schedules 100,000 units in under 10 s.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script: make `benchmarks.` importable

import atsg  # noqa: E402
from atsg.catalog import Catalog, parse_catalog  # noqa: E402
from atsg.model import Atsg, Detection, Image, Manual  # noqa: E402
from atsg.plan import SCHEDULERS, Options, Problem, problem  # noqa: E402
from atsg.plan.cell import Cell, Holding, parse_cell, seconds  # noqa: E402
from atsg.plan.schedulers import cpsat  # noqa: E402
from atsg.plan.timeline import Plan, expand  # noqa: E402
from atsg.plan.validate import violation  # noqa: E402
from benchmarks.synth_manuals import synthesize  # noqa: E402

SIZES = (20, 60, 85, 200, 1000, 10_000, 100_000)
SYNTH_TOOLS = ("hoist", "screwdriver", "hex_key")
SYNTH_MOTIONS = {"mount": 8.0, "bolt": 5.0}


def cell_data(name: str) -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load((ROOT / "cells" / f"{name}.yaml").read_text())
    return data


def synth_cell_data() -> dict[str, Any]:
    """The dual-arm cell's YAML data with the tools and motions of benchmarks/synth_manuals.py added."""
    data = cell_data("dual-arm")
    for arm in data["arms"]:
        arm["tools"] = [*arm["tools"], *SYNTH_TOOLS]
    data["motions"].update(SYNTH_MOTIONS)
    return data


def synth_cell() -> Cell:
    """The dual-arm cell with the tools and motions of benchmarks/synth_manuals.py added."""
    return parse_cell(synth_cell_data())


def small_manual(units: int) -> tuple[Catalog, Manual]:
    """A modular product of exactly ``units`` units (at least 10): modules of a frame, two panels, four screws
    and two dowels (8 units each) built apart, then mounted on a chassis and bolted (the rest)."""
    k = max(1, units // 10)
    bolts = units - 9 * k
    parts: dict[str, dict[str, Any]] = {"chassis": {"role": "body", "rank": 100, "count": 1, "hand": "gripper"}}
    images: list[Image] = []
    for m in range(k):
        parts[f"m{m}_frame"] = {"role": "body", "rank": 50, "count": 1, "hand": "gripper"}
        parts[f"m{m}_panel"] = {"role": "body", "rank": 10, "count": 2, "hand": "gripper"}
        labels = [f"m{m}_frame", f"m{m}_panel", f"m{m}_panel", *["screw"] * 4]
        images += [Image(f"m{m}-1", tuple(Detection(x) for x in labels)),
                   Image(f"m{m}-2", (Detection("dowel"), Detection("dowel")))]
    final = ["chassis", *(f"m{m}_frame" for m in range(k)), *["bolt"] * bolts]
    images.append(Image("mount", tuple(Detection(x) for x in final)))
    parts["screw"] = {"role": "fastener", "rank": 1, "count": 4 * k, "hand": "wrench"}
    parts["dowel"] = {"role": "fastener", "rank": 1, "count": 2 * k, "hand": "mallet"}
    if bolts:
        parts["bolt"] = {"role": "fastener", "rank": 1, "count": bolts, "hand": "wrench"}
    actions = [{"main": "*", "part": "screw", "motion": "screw"}, {"main": "*", "part": "dowel", "motion": "insert"},
               {"main": "*", "part": "bolt", "motion": "screw"}, {"main": "*", "part": "*", "motion": "place"}]
    return parse_catalog({"product": f"modules-{units}", "parts": parts, "actions": actions}), Manual(tuple(images))


def examples() -> list[tuple[str, Atsg]]:
    out = []
    for folder in sorted(p for p in (ROOT / "examples").iterdir() if (p / "catalog.yaml").exists()):
        catalog = atsg.load_catalog(folder / "catalog.yaml")
        for det in sorted(folder.glob("detections*.json")):
            name = folder.name + ("" if det.stem == "detections" else det.stem.removeprefix("detections"))
            out.append((name, atsg.build(catalog, atsg.load_detections(det, catalog))))
    return out


def generated(units: int) -> Atsg:
    if units < 85:  # below what synth_manuals makes (10 images)
        return atsg.build(*small_manual(units))
    s = synthesize(max(10, units // 10))
    return atsg.build(s.catalog, s.manual)


def run(prob: Problem, name: str, options: Options) -> tuple[Plan, float]:
    """Return the validated plan of scheduler ``name`` and the seconds the scheduler itself took."""
    clock = time.perf_counter()
    sched = SCHEDULERS[name](prob, options)
    took = time.perf_counter() - clock
    plan = expand(prob, sched, name)
    found = violation(prob, plan)
    if found is not None:
        raise SystemExit(f"{name} broke a constraint on {prob.product}: {found}")
    return plan, took


def cells(plan: Plan, took: float) -> str:
    m = plan.metrics
    proof = {True: " ✓", False: "", None: ""}[m.optimal]
    return f"{seconds(m.makespan):g} | {m.ratio:.3f}{proof} | {sum(m.tool_changes)} | {took:.2f}"


def row(label: str, graph: Atsg, cell: Cell, options: Options, with_cpsat: bool) -> dict[str, Plan]:
    prob = problem(graph, cell)
    plans: dict[str, Plan] = {}
    parts = [label, str(len(prob.tasks)), f"{seconds(prob.lower_bound):g}"]
    for name in SCHEDULERS:
        if name == "cpsat" and (not with_cpsat or len(prob.tasks) > cpsat.MAX_TASKS):
            parts.append("— | — | — | —")
            continue
        plans[name], took = run(prob, name, options)
        parts.append(cells(plans[name], took))
    print("| " + " | ".join(parts) + " |", flush=True)
    return plans


def header() -> None:
    cols = ["manual", "units", "lower bound (s)"]
    for name in SCHEDULERS:
        cols += [f"{name} makespan (s)", "ratio", "changes", "time (s)"]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="*", default=list(SIZES), help="generated manuals, in units")
    ap.add_argument("--time-limit", type=float, default=10.0, help="cpsat's time limit per manual (s)")
    ap.add_argument("--workers", type=int, default=2, help="cpsat's threads")
    ap.add_argument("--no-generated", action="store_true")
    args = ap.parse_args()
    options = Options(time_limit=args.time_limit, workers=args.workers)
    dual, single = parse_cell(cell_data("dual-arm")), parse_cell(cell_data("single-arm"))

    print(f"Dual-arm cell, {args.time_limit:g} s cpsat limit, {args.workers} workers; ratio = makespan / lower "
          "bound, ✓ = cpsat proved the optimum.\n")
    header()
    found = examples()
    duals = {name: row(name, graph, dual, options, True) for name, graph in found}
    if not args.no_generated:
        big = synth_cell()
        for units in args.sizes:
            clock = time.perf_counter()
            graph = generated(units)
            print(f"<!-- generated {len(graph.units)} units in {time.perf_counter() - clock:.1f} s -->", flush=True)
            row(f"generated {units:,}", graph, big if units >= 85 else dual, options, True)

    print("\nSingle arm vs dual arm (best plan of each; fixture holding, then holding by arm on the dual-arm cell):\n")
    print("| manual | single-arm makespan (s) | dual-arm makespan (s) | speed-up | dual-arm, holding: arm (s) |")
    print("|---|---|---|---|---|")
    held = dataclasses.replace(dual, holding=Holding.ARM)
    for name, graph in found:
        one = min(run(problem(graph, single), s, options)[0].metrics.makespan for s in ("list", "cpsat"))
        two = min(p.metrics.makespan for p in duals[name].values())
        arm = min(run(problem(graph, held), s, options)[0].metrics.makespan for s in ("list", "cpsat"))
        print(f"| {name} | {seconds(one):g} | {seconds(two):g} | {one / two:.2f}x | {seconds(arm):g} |", flush=True)


if __name__ == "__main__":
    main()
