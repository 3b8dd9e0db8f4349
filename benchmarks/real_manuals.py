"""How well the print of real manuals is read: inventory, counts, articles, printed steps, callouts.

    .venv/bin/python benchmarks/real_manuals.py                     # the manuals in ../shared/real-manuals/
    .venv/bin/python benchmarks/real_manuals.py --manuals A.pdf B.pdf --json out/real.json
    .venv/bin/python benchmarks/real_manuals.py --generated 30         # and 30 generated ikea-layout manuals

Each manual's PDF is read as ``atsg catalog`` reads it (150 dpi, PP-OCR on our glyph lines, the text
layer inside the page box) and compared with the truth file beside it (same stem, ``.json``, or
``manual.json`` as ``atsg synth --layout ikea`` writes it; the format is described in
../shared/real-manuals/README.md). ``--generated N`` draws N manuals with ``atsg synth --layout ikea``
(the bundled products in turn, seeds 0, 1, ...) and reports them apart from the real ones:
- inventory articles found: truth items whose article is an item read; counts right: of those, the count;
- steps: the printed step numbers read, with their pages, equal to the truth's (exact list per manual);
- callouts: each truth callout matched to a read one of its step with the same count and article;
- page kinds: a read kind is right when it is the truth's kind or one of its ``also`` (we do not tell
  the tools pictograms from other info: ``info`` stands for both);
- seconds per page, wall-clock on the shared machine, and as a ratio to rendering the same pages (the
  baseline, measured in the same run).
- repeats: steps whose "Kx" mark (beside the step, in no callout) is read with the truth's K, and the
  steps read as repeated that the truth does once (or with another K).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
ATSG = Path(sys.executable).with_name("atsg")
PRODUCTS = ("office-chair", "stool", "bookshelf", "trestle-stool")
SHARED = ROOT.parent / "shared" / "real-manuals"

from atsg.cli.catalog_cmd import read_file  # noqa: E402
from atsg.ingest import open_manual  # noqa: E402
from atsg.read.model import ManualText  # noqa: E402

TARGETS = {"articles": 0.95, "counts": 0.90, "steps_exact": 0.90, "callouts": 0.90, "s_per_page": 1.0}
# On generated manuals, where the truth is exact (issue 11): items, counts and articles 98%, step lists 95%;
# callouts are held to the real manuals' 90%.
GENERATED = {"items": 0.98, "articles": 0.98, "counts": 0.98, "steps_exact": 0.95, "callouts": 0.90,
             "s_per_page": 1.0}
_SAME = {"tools": "info"}


def _within(box: tuple[float, float, float, float], truth: list[float]) -> bool:
    cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
    return truth[0] <= cx <= truth[2] and truth[1] <= cy <= truth[3]


def score(read: ManualText, truth: dict[str, Any]) -> dict[str, Any]:
    """Return the figures of one manual."""
    inv = truth["inventory"]
    assert isinstance(inv, list)
    by_article = {it.article: it for it in read.items if it.article is not None}
    found = [t for t in inv if t["article"] in by_article]
    # An item is found where an item read lies on its drawing (truth with boxes), else by its article.
    items_found = sum(1 for t in inv if (any(it.page == t["page"] and _within(it.box, t["box"]) for it in read.items)
                                         if t.get("box") else t["article"] in by_article))
    counts = [t for t in found if by_article[t["article"]].count == t["count"]]
    steps = truth["steps"]
    assert isinstance(steps, list)
    true_steps = [(s["number"], s["page"]) for s in steps]
    read_steps = [(s.number, s.page) for s in read.steps]
    true_calls = [(s["number"], c["count"], c["article"]) for s in steps for c in s["callouts"]]
    left = Counter((c.step, c.count, c.article) for c in read.callouts)
    matched = 0
    for key in true_calls:
        if left[key] > 0:
            left[key] -= 1
            matched += 1
    kinds = truth["page_kinds"]
    assert isinstance(kinds, list)
    right_kinds = 0
    for k, got in zip(kinds, read.kinds, strict=True):
        allowed = {_SAME.get(x, x) for x in [k["kind"], *k.get("also", [])]}
        right_kinds += _SAME.get(got.kind, got.kind) in allowed
    # Repeats: each step's "Kx" read (1: none) against the truth's (null: done once).
    true_repeat = {s["number"]: s.get("repeat") or 1 for s in steps}
    read_repeat = {s.number: s.repeat for s in read.steps}
    repeats = sum(1 for n, k in true_repeat.items() if k > 1)
    repeats_right = sum(1 for n, k in true_repeat.items() if k > 1 and read_repeat.get(n) == k)
    repeats_false = sum(1 for n, k in read_repeat.items() if k > 1 and true_repeat.get(n, 1) != k)
    return {"items": len(inv), "items_found": items_found, "articles": len(found), "counts": len(counts),
            "steps_exact": read_steps == true_steps, "steps_true": len(true_steps), "steps_read": len(read_steps),
            "callouts": len(true_calls),
            "callouts_right": matched, "callouts_read": len(read.callouts), "pages": len(kinds),
            "kinds_right": right_kinds, "repeats": repeats, "repeats_right": repeats_right,
            "repeats_false": repeats_false,
            "missed_callouts": sorted((Counter(true_calls) - Counter((c.step, c.count, c.article)
                                                                     for c in read.callouts)).elements(), key=str)}


def truth_of(pdf: Path) -> dict[str, Any]:
    """Return the truth beside a manual: ``NAME.json``, or ``manual.json`` as atsg synth writes it."""
    path = pdf.with_suffix(".json")
    return dict(json.loads((path if path.is_file() else pdf.parent / "manual.json").read_text()))


def measure(manuals: list[tuple[str, Path]], dpi: float, title: str,
            targets: dict[str, float]) -> tuple[list[dict[str, Any]], dict[str, float]]:
    """Read and score each manual; print its row and the totals against the targets."""
    rows: list[dict[str, Any]] = []
    print(f"\n{title}")
    print(f"{'manual':<22} {'items':>5} {'found':>5} {'articles':>8} {'counts':>6} {'steps':>9} {'exact':>5} "
          f"{'callouts':>8} {'repeats':>7} {'kinds':>5} {'s/page':>6} {'x render':>8}")
    for name, pdf in manuals:
        truth = truth_of(pdf)
        t0 = time.perf_counter()
        n = sum(1 for _ in open_manual(pdf, dpi))
        render = time.perf_counter() - t0
        t0 = time.perf_counter()
        _, read = read_file(pdf, dpi)
        spent = time.perf_counter() - t0
        row = score(read, truth) | {"manual": name, "s_per_page": spent / n, "x_render": spent / max(render, 1e-9)}
        rows.append(row)
        print(f"{name:<22} {row['items']:>5} {row['items_found']:>5} {row['articles']:>8} {row['counts']:>6} "
              f"{row['steps_read']:>4}/{row['steps_true']:<4} {'yes' if row['steps_exact'] else 'no':>5} "
              f"{row['callouts_right']:>3}/{row['callouts']:<4} {row['repeats_right']:>3}/{row['repeats']:<3} "
              f"{row['kinds_right']:>2}/{row['pages']:<2} "
              f"{row['s_per_page']:>6.2f} {row['x_render']:>8.1f}")
        if row["missed_callouts"]:
            print(f"{'':<22} callouts not read right (step, count, article): {row['missed_callouts']}")
        if row["repeats_false"]:
            print(f"{'':<22} repeats read on steps done once (or with another count): {row['repeats_false']}")
    items = sum(int(r["items"]) for r in rows)
    pages = sum(int(r["pages"]) for r in rows)
    total = {
        "items": sum(int(r["items_found"]) for r in rows) / max(1, items),
        "articles": sum(int(r["articles"]) for r in rows) / max(1, items),
        "counts": sum(int(r["counts"]) for r in rows) / max(1, items),
        "steps_exact": sum(bool(r["steps_exact"]) for r in rows) / max(1, len(rows)),
        "callouts": sum(int(r["callouts_right"]) for r in rows)
        / max(1, sum(int(r["callouts"]) for r in rows)),
        "s_per_page": sum(float(r["s_per_page"]) * int(r["pages"]) for r in rows) / max(1, pages),
    }
    print()
    for key, target in targets.items():
        value = total[key]
        ok = value <= target if key == "s_per_page" else value >= target
        shown = f"{value:.2f} s" if key == "s_per_page" else f"{100 * value:.0f}%"
        bound = f"<= {target} s" if key == "s_per_page" else f">= {100 * target:.0f}%"
        print(f"{'ok  ' if ok else 'MISS'} {key:<12} {shown:>8}  (target {bound})")
    repeats = sum(int(r["repeats"]) for r in rows)
    right = sum(int(r["repeats_right"]) for r in rows)
    false = sum(int(r["repeats_false"]) for r in rows)
    print(f"repeats found {right}/{repeats}, {false} read where the truth has none (or another count)")
    total["repeats"] = right / max(1, repeats)
    return rows, total


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manuals", nargs="*", type=Path, default=None)
    ap.add_argument("--generated", type=int, default=0, help="Also this many generated ikea-layout manuals.")
    ap.add_argument("--first-seed", type=int, default=0,
                    help="Seed of the first generated manual of each product (the readers were developed on 0-7: "
                         "100 measures them on manuals never looked at).")
    ap.add_argument("--dpi", type=float, default=150.0)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    manuals = args.manuals if args.manuals else sorted(SHARED.glob("*.pdf"))
    out: dict[str, object] = {}
    if manuals:
        out["real"] = measure([(m.stem, m) for m in manuals], args.dpi, "real manuals", TARGETS)
    if args.generated:
        with tempfile.TemporaryDirectory() as tmp:
            out["generated"] = measure(generated(args.generated, Path(tmp), args.first_seed), args.dpi,
                                       "generated ikea-layout manuals (atsg synth --layout ikea)", GENERATED)
    return finish(out, args.json)


def generated(count: int, folder: Path, first_seed: int = 0) -> list[tuple[str, Path]]:
    """Return ``count`` manuals drawn by ``atsg synth --layout ikea`` into ``folder`` (the bundled
    products in turn, seeds ``first_seed``, ``first_seed + 1``, ...), each named and with its PDF."""
    made = []
    for k in range(count):
        product, seed = PRODUCTS[k % len(PRODUCTS)], first_seed + k // len(PRODUCTS)
        into = folder / f"{product}-{seed}"
        subprocess.run([str(ATSG), "synth", product, "--layout", "ikea", "--seed", str(seed), "--out", str(into)],
                       check=True, capture_output=True)
        made.append((f"{product} seed {seed}", into / "manual.pdf"))
    return made


def finish(out: dict[str, object], path: Path | None) -> int:
    """Write the figures to ``path`` (JSON) if given; return the exit code (2: no manual was measured)."""
    if not out:
        print(f"no manuals (looked in {SHARED})", file=sys.stderr)
        return 2
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(out, indent=1, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
