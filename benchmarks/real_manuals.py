"""How well the print of real manuals is read: inventory, counts, articles, printed steps, callouts.

    .venv/bin/python benchmarks/real_manuals.py                     # the manuals in ../shared/real-manuals/
    .venv/bin/python benchmarks/real_manuals.py --manuals A.pdf B.pdf --json out/real.json

Each manual's PDF is read as ``atsg catalog`` reads it (150 dpi, PP-OCR on our glyph lines, the text
layer inside the page box) and compared with the truth file beside it (same stem, ``.json``; the format
is described in ../shared/real-manuals/README.md):
- inventory articles found: truth items whose article is an item read; counts right: of those, the count;
- steps: the printed step numbers read, with their pages, equal to the truth's (exact list per manual);
- callouts: each truth callout matched to a read one of its step with the same count and article;
- page kinds: a read kind is right when it is the truth's kind or one of its ``also`` (we do not tell
  the tools pictograms from other info: ``info`` stands for both);
- seconds per page, wall-clock on the shared machine, and as a ratio to rendering the same pages (the
  baseline, measured in the same run).
Repeats ("2x" beside a step) are not read here (issue 11 item 4); the truth's count is printed.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "real-manuals"

from atsg.cli.catalog_cmd import read_file  # noqa: E402
from atsg.ingest import open_manual  # noqa: E402
from atsg.read.model import ManualText  # noqa: E402

TARGETS = {"articles": 0.95, "counts": 0.90, "steps_exact": 0.90, "callouts": 0.90, "s_per_page": 1.0}
_SAME = {"tools": "info"}


def score(read: ManualText, truth: dict[str, object]) -> dict[str, object]:
    """Return the figures of one manual."""
    inv = truth["inventory"]
    assert isinstance(inv, list)
    by_article = {it.article: it for it in read.items if it.article is not None}
    found = [t for t in inv if t["article"] in by_article]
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
    repeats = sum(1 for s in steps if s.get("repeat"))
    return {"items": len(inv), "articles": len(found), "counts": len(counts), "steps_exact": read_steps == true_steps,
            "steps_true": len(true_steps), "steps_read": len(read_steps), "callouts": len(true_calls),
            "callouts_right": matched, "callouts_read": len(read.callouts), "pages": len(kinds),
            "kinds_right": right_kinds, "repeats": repeats,
            "missed_callouts": sorted((Counter(true_calls) - Counter((c.step, c.count, c.article)
                                                                     for c in read.callouts)).elements(), key=str)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manuals", nargs="*", type=Path, default=None)
    ap.add_argument("--dpi", type=float, default=150.0)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    manuals = args.manuals if args.manuals else sorted(SHARED.glob("*.pdf"))
    if not manuals:
        print(f"no manuals (looked in {SHARED})", file=sys.stderr)
        return 2
    rows = []
    print(f"{'manual':<16} {'items':>5} {'articles':>8} {'counts':>6} {'steps':>9} {'exact':>5} {'callouts':>8} "
          f"{'kinds':>5} {'s/page':>6} {'x render':>8}")
    for pdf in manuals:
        truth = json.loads(pdf.with_suffix(".json").read_text())
        t0 = time.perf_counter()
        pages = open_manual(pdf, args.dpi)
        n = sum(1 for _ in pages)
        render = time.perf_counter() - t0
        t0 = time.perf_counter()
        _, read = read_file(pdf, args.dpi)
        spent = time.perf_counter() - t0
        row = score(read, truth) | {"manual": pdf.stem, "s_per_page": spent / n, "x_render": spent / max(render, 1e-9)}
        rows.append(row)
        print(f"{pdf.stem:<16} {row['items']:>5} {row['articles']:>8} {row['counts']:>6} "
              f"{row['steps_read']:>4}/{row['steps_true']:<4} {'yes' if row['steps_exact'] else 'no':>5} "
              f"{row['callouts_right']:>3}/{row['callouts']:<4} {row['kinds_right']:>2}/{row['pages']:<2} "
              f"{row['s_per_page']:>6.2f} {row['x_render']:>8.1f}")
        if row["missed_callouts"]:
            print(f"{'':<16} callouts not read right (step, count, article): {row['missed_callouts']}")
    items = sum(r["items"] for r in rows)
    total = {
        "articles": sum(r["articles"] for r in rows) / max(1, items),
        "counts": sum(r["counts"] for r in rows) / max(1, items),
        "steps_exact": sum(bool(r["steps_exact"]) for r in rows) / len(rows),
        "callouts": sum(r["callouts_right"] for r in rows) / max(1, sum(r["callouts"] for r in rows)),
        "s_per_page": sum(r["s_per_page"] * r["pages"] for r in rows) / sum(r["pages"] for r in rows),
    }
    print()
    for key, target in TARGETS.items():
        value = total[key]
        ok = value <= target if key == "s_per_page" else value >= target
        shown = f"{value:.2f} s" if key == "s_per_page" else f"{100 * value:.0f}%"
        bound = f"<= {target} s" if key == "s_per_page" else f">= {100 * target:.0f}%"
        print(f"{'ok  ' if ok else 'MISS'} {key:<12} {shown:>8}  (target {bound})")
    repeats = sum(r["repeats"] for r in rows)
    print(f"repeats in the truth: {repeats} (not read by this reader)")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"manuals": rows, "total": total}, indent=1, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
