"""``atsg run MANUAL.pdf`` with no catalog, against the truth: body parts proposed, fasteners, the verdict.

    .venv/bin/python benchmarks/no_catalog.py                      # the manuals in ../shared/real-manuals/
    .venv/bin/python benchmarks/no_catalog.py --generated 4        # and 4 generated ikea-layout manuals
    .venv/bin/python benchmarks/no_catalog.py --manuals A.pdf --json out/no-catalog.json
    .venv/bin/python benchmarks/no_catalog.py --generated 8 --bodies-only   # the body columns, no run

Each manual is run as ``atsg run MANUAL.pdf --cell none`` runs it (the catalog read from the print
first, then the template detector and the method, 150 dpi), and compared with its truth (the real
manuals' ``NAME.json``, or ``manual.json`` as ``atsg synth --layout ikea`` writes it):
- bodies: the body types proposed and the truth's; a proposed type matches a true one that first appears
  in the same printed step (several in one step: paired by the nearest count, then in order; each
  proposed and each true type used once); ``counts`` is how many matched types have the true count;
- fasteners per step: hardware detections the detector made (origin ``detector``, after decoding, what
  the method sees) against the hardware the truth's ``joins`` say the step uses; ``over`` sums the
  detections beyond the truth's count, per step and type (false or double detections, at least);
  ``callout`` is how many the callouts added;
- the verdict (consistent or not), and the final product's part counts against the truth's ``final``,
  the proposed bodies renamed to their matched true types (an unmatched proposed type counts as wrong).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import re
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script: make `benchmarks.` importable

from atsg.cli.catalog_cmd import Reading, propose_file, read_file  # noqa: E402
from atsg.pipeline import RunOptions, run_manual  # noqa: E402
from benchmarks.real_manuals import SHARED, finish, generated, truth_of  # noqa: E402


def match_bodies(proposed: dict[str, tuple[int, int]], truth: list[dict[str, Any]]) -> dict[str, str]:
    """Return proposed body name -> true body name (``proposed``: name -> (first step, count)); see
    the module for the rule."""
    out: dict[str, str] = {}
    used: set[str] = set()
    for t in truth:
        free = [(abs(c - int(t["count"])), n) for n, (step, c) in proposed.items()
                if step == t["first_step"] and n not in out]
        if free:
            _, name = min(free)
            out[name] = str(t["name"])
            used.add(str(t["name"]))
    return out


def true_fasteners(step: dict[str, Any]) -> Counter[str]:
    """Return the hardware a truth step joins, by type (``a<article>`` or ``h-...``)."""
    got: Counter[str] = Counter()
    for j in step.get("joins") or []:
        part = str(j["part"])
        if re.fullmatch(r"a\d+", part) or part.startswith("h-"):
            got[part] += int(j["count"])
    return got


def run_one(pdf: Path, dpi: float, out: Path, bodies_only: bool = False) -> dict[str, Any]:
    """Run one manual with no catalog and score it against its truth; ``bodies_only``: the reading and
    the proposal alone (the body columns, which the run does not change), not the run."""
    truth = truth_of(pdf)
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        rgb, read = read_file(pdf, dpi)
        proposal = propose_file(pdf, rgb, read, None)
        reading = Reading(pdf, rgb, read, proposal)
        try:
            result = None if bodies_only else run_manual(pdf, reading.catalog_path, out,
                                                         RunOptions(dpi=dpi, cell=None), reading=reading)
        finally:
            reading.close()
    spent = time.perf_counter() - t0
    parts = proposal.catalog["parts"]
    assert isinstance(parts, dict)
    fasteners = {n for n, e in parts.items() if e["role"] == "fastener"}
    proposed = {n: (proposal.first_steps[n], int(e["count"])) for n, e in parts.items() if e["role"] == "body"}
    bodies = list(truth["bodies"])
    named = match_bodies(proposed, bodies)
    true_count = {str(b["name"]): int(b["count"]) for b in bodies}
    counts_right = sum(1 for n, t in named.items() if proposed[n][1] == true_count[t])
    row: dict[str, Any] = {"bodies_proposed": len(proposed), "bodies_true": len(bodies),
                           "bodies_matched": len(named), "body_counts_right": counts_right,
                           "proposed": {n: list(v) for n, v in proposed.items()}, "named": named,
                           "seconds": spent}
    if result is None:
        return row
    per_step: list[str] = []
    det_total = true_total = over = added = 0
    by_number = {s["number"]: s for s in truth["steps"]}
    for im in result.manual.images:
        if im.step is None or im.step not in by_number:
            continue
        want = true_fasteners(by_number[im.step])
        got = Counter(d.label for d in im.detections if d.label in fasteners and d.origin == "detector")
        added += sum(1 for d in im.detections if d.label in fasteners and d.origin != "detector")
        det_total += sum(got.values())
        true_total += sum(want.values())
        over += sum(max(0, got[k] - want.get(k, 0)) for k in got)
        per_step.append(f"{im.step}:{sum(got.values())}/{sum(want.values())}")
    graph = result.graph
    # Hardware keeps its name (a<article>); a proposed body takes its true type's, or stays unmatched.
    final = Counter({named.get(k, f"?{k}" if k in proposed else k): v
                     for k, v in (graph.final.parts if graph.final else ())})
    want_final = Counter({str(k): int(v) for k, v in truth["final"]["parts"].items()})
    kinds = set(final) | set(want_final)
    final_right = sum(1 for k in want_final if final.get(k, 0) == want_final[k])
    return row | {"fasteners_detected": det_total, "fasteners_true": true_total, "over": over,
                  "callout_added": added, "per_step": " ".join(per_step), "consistent": graph.consistent,
                  "final_right": final_right, "final_types": len(want_final), "final_exact": final == want_final,
                  "final_wrong": sorted(f"{k} {final.get(k, 0)}/{want_final.get(k, 0)}" for k in kinds
                                        if final.get(k, 0) != want_final.get(k, 0))}


def measure(manuals: list[tuple[str, Path]], dpi: float, title: str, keep: Path | None = None,
            bodies_only: bool = False) -> list[dict[str, Any]]:
    """Run and score each manual; print its row, its per-step fasteners and what the final got wrong;
    the run folders go into ``keep`` (one per manual), else into a temporary folder; ``bodies_only``:
    the body columns alone (see :func:`run_one`)."""
    print(f"\n{title}")
    print(f"{'manual':<22} {'bodies':>7} {'matched':>7} {'counts':>6}"
          + ("" if bodies_only else f" {'fast det/true':>13} {'over':>4} {'callout':>7} {'verdict':>14} "
             f"{'final right':>11}") + f" {'s':>5}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, pdf in manuals:
            row = run_one(pdf, dpi, (keep or Path(tmp)) / re.sub(r"[^A-Za-z0-9]+", "-", name),
                          bodies_only) | {"manual": name}
            rows.append(row)
            ran = "" if bodies_only else (
                f" {row['fasteners_detected']:>6}/{row['fasteners_true']:<6} {row['over']:>4} "
                f"{row['callout_added']:>7} {'consistent' if row['consistent'] else 'NOT consistent':>14} "
                f"{row['final_right']:>5}/{row['final_types']:<5}")
            print(f"{name:<22} {row['bodies_proposed']:>3}/{row['bodies_true']:<3} {row['bodies_matched']:>7} "
                  f"{row['body_counts_right']:>6}{ran} {row['seconds']:>5.0f}")
            if not bodies_only:
                print(f"{'':<22} fasteners per step (detected/true): {row['per_step']}")
            print(f"{'':<22} proposed (first step, count): {row['proposed']}, matched: {row['named']}")
            if row.get("final_wrong"):
                print(f"{'':<22} final, got/true: {', '.join(row['final_wrong'])}")
    n = max(1, len(rows))
    ran = "" if bodies_only else (
        f", consistent {sum(bool(r['consistent']) for r in rows)}/{len(rows)}, "
        f"final exact {sum(bool(r['final_exact']) for r in rows)}/{len(rows)}, "
        f"fasteners detected {sum(r['fasteners_detected'] for r in rows)} for "
        f"{sum(r['fasteners_true'] for r in rows)} true, {sum(r['over'] for r in rows)} over")
    print(f"\nall: body types matched {sum(r['bodies_matched'] for r in rows)}/"
          f"{sum(r['bodies_true'] for r in rows)} (proposed {sum(r['bodies_proposed'] for r in rows)}), "
          f"counts right {sum(r['body_counts_right'] for r in rows)}{ran}; "
          f"{sum(r['seconds'] for r in rows) / n:.0f} s a manual")
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manuals", nargs="*", type=Path, default=None)
    ap.add_argument("--generated", type=int, default=0, help="Also this many generated ikea-layout manuals.")
    ap.add_argument("--no-real", action="store_true", help="Only the generated manuals.")
    ap.add_argument("--dpi", type=float, default=150.0)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--keep", type=Path, default=None, help="Keep each run's folder in this folder.")
    ap.add_argument("--bodies-only", action="store_true",
                    help="The reading and the body proposals alone (the body columns), without the run.")
    args = ap.parse_args()
    manuals = [] if args.no_real else (args.manuals if args.manuals else sorted(SHARED.glob("*.pdf")))
    out: dict[str, object] = {}
    if manuals:
        out["real"] = measure([(m.stem, m) for m in manuals], args.dpi, "real manuals, no catalog", args.keep,
                              args.bodies_only)
    if args.generated:
        with tempfile.TemporaryDirectory() as tmp:
            out["generated"] = measure(generated(args.generated, Path(tmp)), args.dpi,
                                       "generated ikea-layout manuals, no catalog", args.keep, args.bodies_only)
    return finish(out, args.json)


if __name__ == "__main__":
    sys.exit(main())
