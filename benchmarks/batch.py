"""How ``atsg batch`` scales: one job, two jobs, Ray, against a plain loop over the same manuals.

    .venv/bin/python benchmarks/batch.py                    # 40 generated manuals (4 broken on purpose)
    .venv/bin/python benchmarks/batch.py --manuals 12 --detector template

The manuals are generated (office-chair, stool, bookshelf at several seeds), each with its true
detections as its label file, so that a manual costs what the pipeline costs around detection (pages
rendered, images cut, ATSG built, planned by CP-SAT, drawn, reported) unless ``--detector template``;
a few are broken on purpose (a damaged catalog, a damaged PDF). Every configuration runs the same list
into a fresh folder: a plain in-process loop over ``run_pipeline`` (the baseline, no engine at all),
``local --jobs 1``, ``local --jobs 2``, and ``ray`` on a private local Ray with 2 CPUs; then the local
batch is run again with nothing changed (all skipped). It prints manuals per minute, the speed-up over one
job, each engine's overhead per manual against the plain loop measured in the same run, the resume time,
and the projected throughput of a cluster (from the measured per-manual cost).
Targets (issue 15): --jobs 2 >= 1.8x one job; Ray's overhead <= 5% of a manual's time; a resumed batch of
40 manuals with nothing to do in under 2 s.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from atsg.batch import Settings, read_sources, run_batch  # noqa: E402
from atsg.batch.job import run_pipeline  # noqa: E402
from atsg.errors import AtsgError  # noqa: E402
from atsg.synth.manual import synthesize  # noqa: E402
from atsg.synth.writer import read_product, write_manual  # noqa: E402

PRODUCTS = ("office-chair", "stool", "bookshelf")


def make_manuals(root: Path, n: int) -> Path:
    """Write ``n`` manuals under ``root`` and a list naming them; return the list."""
    lines = []
    products = {p: read_product(p) for p in PRODUCTS}
    for i in range(n):
        product = PRODUCTS[i % len(PRODUCTS)]
        name = f"{product}-{i:03d}"
        folder = root / "manuals" / name
        write_manual(synthesize(products[product], seed=i, dpi=150), folder)
        if i % 10 == 3:
            (folder / "catalog.yaml").write_text("parts: {seat: {role: body}}\n")  # no count: bad input
        if i % 10 == 7:
            (folder / "manual.pdf").write_bytes((folder / "manual.pdf").read_bytes()[:300])  # truncated
        lines.append(f"- {{name: {name}, manual: manuals/{name}/manual.pdf, catalog: manuals/{name}/catalog.yaml, "
                     f"labels: manuals/{name}/truth-detections.json}}\n")
    listing = root / "manuals.yaml"
    listing.write_text("".join(lines))
    return listing


def plain_loop(listing: Path, out: Path, settings: Settings) -> float:
    start = time.perf_counter()
    for s in read_sources(listing):
        with contextlib.suppress(AtsgError):  # the broken manuals cost what it takes to find the fault
            run_pipeline(s, out / s.name, settings)
    return time.perf_counter() - start


def timed_batch(listing: Path, out: Path, settings: Settings, **kw: object) -> tuple[float, dict[str, int]]:
    start = time.perf_counter()
    result = run_batch(read_sources(listing), out, settings, **kw)  # type: ignore[arg-type]
    seconds = time.perf_counter() - start
    counts: dict[str, int] = {}
    for o in result.outcomes:
        counts[o.status] = counts.get(o.status, 0) + 1
    return seconds, counts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--manuals", type=int, default=40)
    ap.add_argument("--detector", default="labels", choices=("labels", "template"))
    ap.add_argument("--no-ray", action="store_true", help="skip the Ray configuration")
    args = ap.parse_args()
    settings = Settings(detector=args.detector, timeout=600.0)
    root = Path(tempfile.mkdtemp(prefix="atsg-batch-bench-"))
    try:
        t = time.perf_counter()
        listing = make_manuals(root, args.manuals)
        print(f"{args.manuals} manuals generated in {time.perf_counter() - t:.1f} s ({args.detector} detector)")
        n = args.manuals
        plain = plain_loop(listing, root / "plain", settings)
        # (label, seconds, workers): overhead per manual is the engine's core-seconds beyond the loop's.
        rows = [("plain loop (baseline)", plain, 1)]
        one, _ = timed_batch(listing, root / "one", settings, jobs=1)
        rows.append(("local --jobs 1", one, 1))
        two, _ = timed_batch(listing, root / "two", settings, jobs=2)
        rows.append(("local --jobs 2", two, 2))
        if not args.no_ray:
            os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # keep the private Ray on loopback
            ray_s, _ = timed_batch(listing, root / "ray", settings, engine="ray")
            rows.append(("ray (private, 2 CPUs)", ray_s, 2))
        resume, counts = timed_batch(listing, root / "two", settings, jobs=2)
        print(f"\n{'engine':<24}{'seconds':>9}{'manuals/min':>13}{'vs 1 job':>10}{'overhead/manual':>20}")
        for label, secs, workers in rows:
            over = (secs * workers - plain) / n
            print(f"{label:<24}{secs:>9.1f}{n / secs * 60:>13.1f}{one / secs:>9.2f}x"
                  f"{over:>+10.2f} s ({100 * over / (plain / n):>+5.1f}%)")
        print(f"{'resume, nothing to do':<24}{resume:>9.2f}   ({counts})")
        per = plain / n
        print(f"\nper manual: {per:.2f} s on one core; a 10,000-manual catalogue on a cluster of C cores "
              f"takes about 10000 * {per:.2f} / C s (e.g. {10000 * per / 64 / 60:.0f} min on 64 cores)")
        two_ok = one / two >= 1.8
        print(f"{'ok  ' if two_ok else 'MISS'} --jobs 2 >= 1.8x one job ({one / two:.2f}x)")
        if not args.no_ray:
            ray_over = (ray_s * 2 - plain) / plain
            print(f"{'ok  ' if ray_over <= 0.05 else 'MISS'} Ray's overhead <= 5% of a manual's time "
                  f"({100 * ray_over:+.1f}%, start-up included)")
        print(f"{'ok  ' if resume < 2.0 else 'MISS'} resumed batch with nothing to do under 2 s ({resume:.2f} s)")
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
