"""How ``atsg batch`` scales: one job, two jobs, Ray, against a plain loop over the same manuals.

    .venv/bin/python benchmarks/batch.py                    # 40 generated manuals (4 broken on purpose)
    .venv/bin/python benchmarks/batch.py --manuals 12 --detector template

The manuals are generated (office-chair, stool, bookshelf at several seeds), each with its true
detections as its label file, so that a manual costs what the pipeline costs around detection (pages
rendered, images cut, ATSG built, planned by CP-SAT, drawn, reported) unless ``--detector template``;
a few are broken on purpose (a damaged catalog, a damaged PDF). Every configuration runs the same list
into a fresh folder: a plain in-process loop over ``run_pipeline`` (the baseline, no engine at all),
``local --jobs 1``, ``local --jobs 2``, and ``ray`` on a private local Ray with 1 and with 2 CPUs
(started before its batch, its start-up timed apart); then the local batch is run again with nothing
changed (all skipped). It prints manuals per minute, the speed-up over one job, each one-worker engine's
overhead per manual against the plain loop measured in the same run (at the same parallelism, so that
the machine's own scaling is not counted as an engine's), the resume time, and the projected throughput
of a cluster (from the measured per-manual cost).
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
    (root / "first.yaml").write_text(lines[0])  # one good manual: a batch of it costs the engine's start-up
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
        # (label, seconds, workers): an engine's overhead per manual is measured against the plain loop at
        # the same parallelism, one worker, so that the machine's own scaling is not counted as overhead.
        rows = [("plain loop (baseline)", plain, 1, 0.0)]
        first = plain_loop(root / "first.yaml", root / "plain-first", settings)

        def start_up(engine: str, **kw: object) -> float:
            """What a batch costs before its first manual: a batch of one manual less the manual's own."""
            secs, _ = timed_batch(root / "first.yaml", root / f"first-{engine}", settings, engine=engine, **kw)
            return secs - first

        for jobs in (1, 2):
            fixed = start_up("local", jobs=jobs)
            secs, _ = timed_batch(listing, root / f"local{jobs}", settings, jobs=jobs)
            rows.append((f"local --jobs {jobs}", secs, jobs, fixed))
        one, two = rows[1][1], rows[2][1]
        ray_one = ray_two = 0.0
        if not args.no_ray:
            import ray

            os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # keep the private Ray on loopback
            for cpus in (1, 2):
                t = time.perf_counter()
                ray.init(address="local", num_cpus=cpus, include_dashboard=False, log_to_driver=False,
                         configure_logging=False)
                fixed = time.perf_counter() - t + start_up("ray")  # the cluster's start, then its workers'
                secs, _ = timed_batch(listing, root / f"ray{cpus}", settings, engine="ray")
                ray.shutdown()
                rows.append((f"ray (private, {cpus} CPU{'s' if cpus > 1 else ''})", secs, cpus, fixed))
                ray_one, ray_two = (secs, ray_two) if cpus == 1 else (ray_one, secs)
        resume, counts = timed_batch(listing, root / "local2", settings, jobs=2)
        print(f"\n{'engine':<24}{'seconds':>9}{'manuals/min':>13}{'vs 1 job':>10}{'start-up':>10}"
              f"{'overhead/manual, 1 worker':>28}")
        over_of = {}
        for label, secs, workers, fixed in rows:
            # the engine's per-manual cost beyond the loop's, its start-up (paid once per batch) apart
            over_of[label] = (secs - fixed - plain) / n
            over = f"{over_of[label]:+10.2f} s ({100 * over_of[label] * n / plain:>+5.1f}%)" if workers == 1 else ""
            print(f"{label:<24}{secs:>9.1f}{n / secs * 60:>13.1f}{one / secs:>9.2f}x{fixed:>9.1f}s{over:>28}")
        print(f"{'resume, nothing to do':<24}{resume:>9.2f}   ({counts})")
        per = plain / n
        print(f"\nper manual: {per:.2f} s on one core; a 10,000-manual catalogue on a cluster of C cores "
              f"takes about 10000 * {per:.2f} / C s (e.g. {10000 * per / 64 / 60:.0f} min on 64 cores)")
        print(f"{'ok  ' if one / two >= 1.8 else 'MISS'} --jobs 2 >= 1.8x one job ({one / two:.2f}x)")
        if not args.no_ray:
            ray_over = over_of["ray (private, 1 CPU)"] * n / plain
            print(f"{'ok  ' if ray_over <= 0.05 else 'MISS'} Ray's overhead <= 5% of a manual's time "
                  f"({100 * ray_over:+.1f}% on one CPU, its start-up apart; on 2 CPUs {two / ray_two:.2f}x "
                  "the speed of local --jobs 2)")
        print(f"{'ok  ' if resume < 2.0 else 'MISS'} resumed batch with nothing to do under 2 s ({resume:.2f} s)")
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
