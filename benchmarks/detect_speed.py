"""How fast the template detector reads generated manuals, and how well: images per second at 150 dpi
with 1 and 2 jobs, precision and recall per part type at IoU 0.5, and whether the ATSG built from its
detections is exactly the true one.

    .venv/bin/python benchmarks/detect_speed.py                          # office-chair, stool, bookshelf, seed 0
    .venv/bin/python benchmarks/detect_speed.py --products stool --seeds 0 1 2 --jobs 1
    .venv/bin/python benchmarks/detect_speed.py --json out/detect_speed.json

Each manual is drawn by ``atsg synth`` into a temporary folder; its pages are split into instruction
images (not timed), the detector is made from the manual's catalog and template crops (timed apart:
it calibrates the per-type thresholds once per manual), then every instruction image is detected and
scored against the truth. Speed is then measured on a larger batch, so that starting the worker
processes weighs less: the instruction images of ``--speed-seeds`` manuals of the first product, all
read by the first manual's detector, with each number of ``--jobs``. The machine is shared and noisy:
those figures are wall-clock, of one run.

``--baseline SRC`` (the ``src`` folder of another checkout, e.g. ``git worktree add /tmp/base main``)
also measures the detector's process CPU time per instruction image (one job, one thread) on the same
speed batch, for this checkout and for the one at SRC (run in a subprocess with ``PYTHONPATH=SRC``),
alternately, and prints the ratio: CPU time is what a shared machine does not distort, and the ratio
is what the change did.

    .venv/bin/python benchmarks/detect_speed.py --products office-chair --baseline /tmp/base/src

With ``--wall-jobs N`` as well, the two checkouts' images per second with N jobs (wall-clock, the figure
the issue sets) are measured alternately too, and their ratio printed: on a shared machine only the ratio
of runs this close together says anything.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import cv2

ROOT = Path(__file__).resolve().parents[1]
ATSG = Path(sys.executable).with_name("atsg")

from atsg.detect import DetectorInput, detect_all  # noqa: E402
from atsg.detect.nms import iou  # noqa: E402
from atsg.detect.template import create  # noqa: E402
from atsg.errors import AtsgError  # noqa: E402
from atsg.eval.detection import RunImage, Tally, pair_images, score_detections  # noqa: E402
from atsg.eval.truth import read_truth  # noqa: E402
from atsg.eval.units import compare_units  # noqa: E402
from atsg.ingest import PARTS, instruction_images  # noqa: E402
from atsg.ingest.pagekinds import classify  # noqa: E402
from atsg.io.catalog import read_catalog  # noqa: E402
from atsg.method import build  # noqa: E402
from atsg.model import Detection, Image, Manual  # noqa: E402


@dataclass
class Result:
    product: str
    seed: int
    images: int
    setup: float
    seconds: dict[int, float]
    tallies: dict[str, Tally]
    exact: bool | None
    note: str
    found: list[tuple[str, tuple[Detection, ...]]]


def synth(product: str, seed: int, folder: Path) -> Path:
    out = folder / f"{product}-{seed}"
    if (out / "truth.json").exists():
        return out
    subprocess.run([str(ATSG), "synth", product, "--out", str(out), "--seed", str(seed)], check=True,
                   capture_output=True, text=True)
    return out


def measure(product: str, seed: int, folder: Path, jobs: list[int]) -> Result:
    """Return the figures of one manual (detected with each number of ``jobs``; none: one job, untimed)."""
    manual = synth(product, seed, folder)
    catalog_path = manual / "catalog.yaml"
    cat = read_catalog(catalog_path)
    images = instruction_images(manual / "manual.pdf", 150)
    cv2.setNumThreads(1)  # one job, one core: what --jobs N means
    t0 = time.perf_counter()
    detector = create(DetectorInput(cat, catalog_path))
    setup = time.perf_counter() - t0
    seconds: dict[int, float] = {}
    found = detect_all(detector, images, 1) if not jobs else []
    for n in jobs:
        fresh = create(DetectorInput(cat, catalog_path)) if n != jobs[0] else detector
        t0 = time.perf_counter()
        found = detect_all(fresh, images, n)
        seconds[n] = time.perf_counter() - t0
    ims, dets, kinds = classify(images, found, cat)
    truth = read_truth(manual / "truth.json")
    run, step = [], 0
    for im, d, k in zip(ims, dets, kinds, strict=True):
        step += k != PARTS
        run.append(RunImage(im.name, im.page, im.region, k, step if k != PARTS else None, d))
    score = score_detections(truth, run)
    exact: bool | None = None
    note = ""
    try:
        graph = build(cat, Manual(tuple(Image(im.name, d, k) for im, d, k in zip(ims, dets, kinds, strict=True))))
        steps = {id(t): n for n, t in enumerate(truth.steps, start=1)}
        step_map = {run[j].step: steps[id(truth.images[i])] for i, j in pair_images(truth.images, run)
                    if run[j].step is not None and id(truth.images[i]) in steps}
        exact = compare_units(graph, truth.units, step_map).exact  # type: ignore[arg-type]
    except AtsgError as exc:
        note = exc.message[:70]
    return Result(product, seed, len(images), setup, seconds, {t.label: t for t in score.classes}, exact, note,
                  [(im.name, d) for im, d in zip(images, found, strict=True)])


def measure_speed(product: str, seeds: list[int], folder: Path, jobs: list[int]) -> tuple[int, dict[int, float]]:
    """Return how many instruction images the ``seeds`` manuals of ``product`` have, and the seconds
    the first manual's template detector takes to read them all with each number of ``jobs``."""
    manuals = [synth(product, s, folder) for s in seeds]
    images = [im for m in manuals for im in instruction_images(m / "manual.pdf", 150)]
    cat = read_catalog(manuals[0] / "catalog.yaml")
    cv2.setNumThreads(1)
    seconds: dict[int, float] = {}
    for n in jobs:
        detector = create(DetectorInput(cat, manuals[0] / "catalog.yaml"))
        t0 = time.perf_counter()
        detect_all(detector, images, n)
        seconds[n] = time.perf_counter() - t0
    return len(images), seconds


def cpu_per_image(product: str, seeds: list[int], folder: Path) -> float:
    """Return the process CPU seconds the first manual's template detector takes per instruction image
    of the ``seeds`` manuals of ``product`` (one job, one thread; making the detector not counted)."""
    manuals = [synth(product, s, folder) for s in seeds]
    images = [im for m in manuals for im in instruction_images(m / "manual.pdf", 150)]
    cat = read_catalog(manuals[0] / "catalog.yaml")
    cv2.setNumThreads(1)
    detector = create(DetectorInput(cat, manuals[0] / "catalog.yaml"))
    t0 = time.process_time()
    for im in images:
        detector(im)
    return (time.process_time() - t0) / len(images)


def baseline_cpu(src: Path, product: str, seeds: list[int], folder: Path, jobs: int = 0) -> float:
    """Return :func:`cpu_per_image` of the atsg at ``src`` (with ``jobs``: the images per second of
    :func:`measure_speed` with that many jobs instead), measured in a subprocess."""
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run([sys.executable, __file__, "--cpu-only", product, "--speed-seeds", *map(str, seeds),
                          "--folder", str(folder), "--wall-jobs", str(jobs)], check=True, capture_output=True,
                         text=True, env=env)
    return float(out.stdout.strip().splitlines()[-1])


def baseline_detections(src: Path, products: list[str], seeds: list[int], folder: Path) -> list[dict[str, object]]:
    """Return the manuals' figures and detections of the atsg at ``src`` (:func:`manuals_json`), run in a subprocess."""
    env = {**os.environ, "PYTHONPATH": str(src)}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "base.json"
        subprocess.run([sys.executable, __file__, "--no-speed", "--products", *products, "--seeds", *map(str, seeds),
                        "--folder", str(folder), "--json", str(out)], check=True, capture_output=True, env=env)
        manuals: list[dict[str, object]] = json.loads(out.read_text())["manuals"]
    return manuals


def compare(src: Path, product: str, seeds: list[int], folder: Path, rounds: int, jobs: int = 0) -> None:
    """Print this checkout's and the baseline's CPU seconds per image, ``rounds`` times alternately (with
    ``jobs``, also their images per second with that many jobs, wall-clock, alternately too)."""
    ours, theirs = [], []
    for _ in range(rounds):
        theirs.append(baseline_cpu(src, product, seeds, folder))
        ours.append(baseline_cpu(ROOT / "src", product, seeds, folder))
    a, b = min(ours), min(theirs)
    print(f"\nCPU per instruction image ({product}, seeds {seeds}, best of {rounds}): this checkout {a:.3f} s, "
          f"baseline {b:.3f} s: {b / a:.2f}x; on 2 cores with 2 jobs that is at most {2 / a:.2f} images/s "
          f"(baseline {2 / b:.2f})")
    if jobs:
        fast, slow = [], []
        for _ in range(rounds):
            slow.append(baseline_cpu(src, product, seeds, folder, jobs))
            fast.append(baseline_cpu(ROOT / "src", product, seeds, folder, jobs))
        print(f"images/s with {jobs} jobs, wall-clock (best of {rounds}, alternating): this checkout {max(fast):.2f}, "
              f"baseline {max(slow):.2f}: {max(fast) / max(slow):.2f}x")


def agreement(ours: list[Result], theirs: list[dict[str, object]]) -> tuple[int, int, int]:
    """Return, over every instruction image of the same manuals, how many detections the two runs share
    (same type, IoU >= 0.5, matched one to one, best score first), and how many only each run has."""
    same = only_ours = only_theirs = 0
    base = {(m["product"], m["seed"]): m["found"] for m in theirs}
    for r in ours:
        other = dict(base[(r.product, r.seed)])  # type: ignore[call-overload]
        for name, dets in r.found:
            left = list(other.get(name, []))
            for d in sorted(dets, key=lambda d: -d.score):
                j = next((j for j, (label, _, box) in enumerate(left)
                          if label == d.label and d.box is not None and iou(d.box, tuple(box)) >= 0.5), None)
                if j is None:
                    only_ours += 1
                else:
                    same += 1
                    left.pop(j)
            only_theirs += len(left)
    return same, only_ours, only_theirs


def manuals_json(results: list[Result]) -> list[dict[str, object]]:
    return [{"product": r.product, "seed": r.seed, "images": r.images, "setup_s": r.setup, "exact": r.exact,
             "note": r.note, "tallies": {k: [t.tp, t.fp, t.fn] for k, t in r.tallies.items()},
             "found": [[name, [[d.label, d.score, d.box] for d in dets]] for name, dets in r.found]}
            for r in results]


def summary(label: str, manuals: list[dict[str, object]]) -> str:
    """Return one line: precision, recall and exact ATSGs over ``manuals`` (as :func:`manuals_json` writes them)."""
    tp = fp = fn = 0
    for m in manuals:
        for a, b, c in m["tallies"].values():  # type: ignore[attr-defined]
            tp, fp, fn = tp + a, fp + b, fn + c
    t = Tally("all", tp, fp, fn)
    exact = sum(bool(m["exact"]) for m in manuals)
    failed = sum(m["exact"] is None for m in manuals)
    return (f"{label:14s} TP {tp:4d} FP {fp:4d} FN {fn:4d}  precision {t.precision:.3f} recall {t.recall:.3f}  "
            f"ATSG exact {exact}/{len(manuals)} (not built {failed})")


def main() -> None:
    if "--cpu-only" in sys.argv:  # the subprocess of baseline_cpu
        ap = argparse.ArgumentParser()
        ap.add_argument("--cpu-only")
        ap.add_argument("--speed-seeds", nargs="+", type=int)
        ap.add_argument("--folder", type=Path)
        ap.add_argument("--wall-jobs", type=int, default=0)
        a = ap.parse_args()
        if a.wall_jobs:
            n, took = measure_speed(a.cpu_only, a.speed_seeds, a.folder, [a.wall_jobs])
            print(n / took[a.wall_jobs])
        else:
            print(cpu_per_image(a.cpu_only, a.speed_seeds, a.folder))
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--products", nargs="+", default=["office-chair", "stool", "bookshelf"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0])
    ap.add_argument("--jobs", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--speed-seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--json", type=Path, help="also write the figures here")
    ap.add_argument("--baseline", type=Path, help="the src folder of another checkout to compare CPU time with")
    ap.add_argument("--rounds", type=int, default=2, help="alternate rounds of the CPU comparison")
    ap.add_argument("--wall-jobs", type=int, default=0, help="with --baseline, also compare images/s with this "
                    "many jobs (wall-clock, alternating)")
    ap.add_argument("--speed-only", action="store_true", help="only the CPU comparison (needs --baseline)")
    ap.add_argument("--no-speed", action="store_true", help="only the detections, their scores and the ATSGs")
    ap.add_argument("--same", type=Path, help="the src folder of another checkout (or a --json file it wrote): "
                    "compare its detections per image")
    ap.add_argument("--folder", type=Path, help="where the generated manuals are kept (default: a temporary folder)")
    args = ap.parse_args()
    if args.speed_only:
        if args.baseline is None:
            ap.error("--speed-only needs --baseline")
        with tempfile.TemporaryDirectory() as tmp:
            compare(args.baseline, args.products[0], args.speed_seeds, args.folder or Path(tmp), args.rounds,
                    args.wall_jobs)
        return
    results: list[Result] = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.folder or Path(tmp)
        for product in args.products:
            for seed in args.seeds:
                r = measure(product, seed, folder, [])
                results.append(r)
                total = Tally("all", sum(t.tp for t in r.tallies.values()), sum(t.fp for t in r.tallies.values()),
                              sum(t.fn for t in r.tallies.values()))
                verdict = {True: "exact", False: "differs", None: f"not built ({r.note})"}[r.exact]
                print(f"{product} seed {seed}: {r.images} images, setup {r.setup:.1f} s; "
                      f"P {total.precision:.2f} R {total.recall:.2f}; ATSG {verdict}", flush=True)
        if args.same is not None and args.same.is_file():  # detections are deterministic: an earlier run's will do
            wanted = {(p, s) for p in args.products for s in args.seeds}
            theirs = [m for m in json.loads(args.same.read_text())["manuals"] if (m["product"], m["seed"]) in wanted]
        elif args.same is not None:
            theirs = baseline_detections(args.same, args.products, args.seeds, folder)
        n_images, seconds = (0, {}) if args.no_speed else measure_speed(args.products[0], args.speed_seeds, folder,
                                                                        args.jobs)
        if args.baseline is not None:
            compare(args.baseline, args.products[0], args.speed_seeds, folder, args.rounds, args.wall_jobs)

    per: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0])
    for r in results:
        for label, t in r.tallies.items():
            per[label][0] += t.tp
            per[label][1] += t.fp
            per[label][2] += t.fn
    print("\nper part type (assembly-step images, IoU 0.5)")
    print(f"{'type':14s} {'TP':>4s} {'FP':>4s} {'FN':>4s} {'precision':>9s} {'recall':>6s}")
    rows = [Tally(k, *v) for k, v in sorted(per.items())]
    rows.append(Tally("all", sum(t.tp for t in rows), sum(t.fp for t in rows), sum(t.fn for t in rows)))
    for t in rows:
        print(f"{t.label:14s} {t.tp:4d} {t.fp:4d} {t.fn:4d} {t.precision:9.2f} {t.recall:6.2f}")
    if args.same is not None:
        mine = manuals_json(results)
        print(f"\n{summary('this checkout', mine)}\n{summary('baseline', theirs)}")
        same, only_ours, only_theirs = agreement(results, theirs)
        print(f"detections per image (type, IoU >= 0.5): {same} in both, {only_ours} only here, "
              f"{only_theirs} only in the baseline")
    if seconds:
        print("\nspeed at 150 dpi: " + ", ".join(f"{n} job{'s' if n > 1 else ''} {n_images / s:.2f} images/s"
                                             for n, s in seconds.items())
              + f" over {n_images} instruction images ({args.products[0]}, seeds {args.speed_seeds}); "
              f"detector setup {sum(r.setup for r in results) / len(results):.1f} s per manual")
    print(f"ATSG exactly true: {sum(bool(r.exact) for r in results)}/{len(results)} manuals")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({
            "manuals": manuals_json(results),
            "speed": {"images": n_images, "images_per_s": {str(n): n_images / s for n, s in seconds.items()}},
            "classes": [{"label": t.label, "tp": t.tp, "fp": t.fp, "fn": t.fn, "precision": t.precision,
                         "recall": t.recall} for t in rows]}, indent=1) + "\n")


if __name__ == "__main__":
    main()
