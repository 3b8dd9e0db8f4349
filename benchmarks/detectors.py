"""The detectors against generated manuals they were never tuned or trained on: template, template +
decoding, trained (``atsg train``'s ONNX model), trained + decoding. Per manual and mode: precision and
recall at IoU 0.5, whether the ATSG is exactly the true one, the exit code ``atsg run`` would give (0
consistent, 1 not, 2 a join no rule knows), and instruction images per second (detection and decoding,
one job; as a ratio to the template detector's in the same run). Per product: the training minutes to
the final mAP@0.5, from the model's ``train.json``.

    .venv/bin/python benchmarks/detectors.py --models out/models          # models/PRODUCT/model.onnx
    .venv/bin/python benchmarks/detectors.py --models out/models --train 20   # train missing ones first
    .venv/bin/python benchmarks/detectors.py --products stool --seeds 100 101 --modes trained trained+decoding

Manuals are drawn with seeds 100-119 (training draws from 10,000 on). The outer loop runs over seeds,
so that a run cut short has seen every product. The machine is shared: figures are wall-clock, of one run.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2

from atsg.decode import decode
from atsg.decode.floor import kept, lower
from atsg.detect import DetectorInput, detect_all
from atsg.detect.onnx import create as create_onnx
from atsg.detect.template import create as create_template
from atsg.errors import AtsgError, MissingActionError
from atsg.eval.detection import RunImage, pair_images, score_detections
from atsg.eval.truth import read_truth
from atsg.eval.units import compare_units
from atsg.ingest import PARTS, instruction_images
from atsg.ingest.cutfrom import read_cuts
from atsg.ingest.model import InstructionImage
from atsg.ingest.pagekinds import classify
from atsg.io.catalog import read_catalog
from atsg.method import build
from atsg.model import Detection, Image, Manual

ATSG = Path(sys.executable).with_name("atsg")
MODES = ("template", "template+decoding", "trained", "trained+decoding")
PRODUCTS = ("office-chair", "stool", "bookshelf")


@dataclass
class Outcome:
    product: str
    seed: int
    mode: str
    images: int
    seconds: float
    tp: int
    fp: int
    fn: int
    exact: bool
    code: int
    note: str
    refused: int = 0  # candidates at or above the threshold that decoding refused
    rescued: int = 0  # candidates below it that decoding took
    fallbacks: int = 0  # images decoded greedily


def synth(product: str, seed: int, folder: Path) -> Path:
    out = folder / f"{product}-{seed}"
    if not (out / "truth.json").exists():
        subprocess.run([str(ATSG), "synth", product, "--out", str(out), "--seed", str(seed)], check=True,
                       capture_output=True, text=True)
    return out


def train(product: str, models: Path, minutes: float) -> None:
    """Train ``product``'s model with ``atsg train`` (on the catalog of its seed-0 manual)."""
    with tempfile.TemporaryDirectory() as tmp:
        manual = synth(product, 0, Path(tmp))
        subprocess.run([str(ATSG), "train", "--catalog", str(manual / "catalog.yaml"), "--product", product,
                        "--out", str(models / product), "--time-budget", str(minutes)], check=True)


def detect(mode: str, images: list[InstructionImage], config: DetectorInput,
           cache: Path | None) -> tuple[list[tuple[Detection, ...]], float, dict[str, float] | float | None]:
    """Return the detector's detections of ``images`` (its candidates down to the floor, for a decoding
    mode), the seconds they took, and the thresholds decoding judges them by. With ``cache``, detections
    and thresholds are kept there (a file per manual and mode) and read back on a later run, so that
    decoding can be measured again without detecting (or calibrating) again; the seconds are those of the
    run that detected."""
    assert config.catalog_path is not None
    path = None if cache is None else cache / f"{config.catalog_path.parent.name}-{mode}.json"
    saved = json.loads(path.read_text()) if path is not None and path.is_file() else None
    if saved is not None and "thresholds" in saved:
        return _found(saved), saved["seconds"], saved["thresholds"]
    detector = create_template(config) if mode.startswith("template") else create_onnx(config)
    thresholds = lower(detector) if mode.endswith("+decoding") else None
    if saved is None:
        t0 = time.perf_counter()
        found = detect_all(detector, images, 1)
        saved = {"seconds": time.perf_counter() - t0, "found": [
            [[d.label, d.score, list(d.box) if d.box else None] for d in im] for im in found]}
    saved["thresholds"] = thresholds
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(saved))
    return _found(saved), saved["seconds"], thresholds


def _found(saved: dict[str, Any]) -> list[tuple[Detection, ...]]:
    return [tuple(Detection(d[0], d[1], tuple(d[2]) if d[2] else None) for d in im) for im in saved["found"]]


def measure(product: str, seed: int, mode: str, manual: Path, model: Path, cache: Path | None = None) -> Outcome:
    catalog_path = manual / "catalog.yaml"
    cat = read_catalog(catalog_path)
    images = instruction_images(manual / "manual.pdf", 150)
    found, detecting, thresholds = detect(mode, images, DetectorInput(cat, catalog_path, model=model), cache)
    t0 = time.perf_counter()
    refused = rescued = fallbacks = 0
    cuts = read_cuts(cat, catalog_path.parent)  # as atsg run does: the parts list the templates were cut from
    if thresholds is not None:  # page kinds from what the detector keeps, as atsg run does
        ims, _, kinds = classify(images, kept(found, thresholds), cat, cuts=cuts)
        parts = frozenset(im.page for im, k in zip(ims, kinds, strict=True) if k == PARTS)
        ims, dets, kinds = classify(images, found, cat, auto=False, parts_pages=parts)
    else:
        ims, dets, kinds = classify(images, found, cat, cuts=cuts)
    the_manual = Manual(tuple(Image(im.name, d, k) for im, d, k in zip(ims, dets, kinds, strict=True)))
    if thresholds is not None:
        decoded = decode(cat, the_manual, thresholds)
        the_manual = decoded.manual
        refused, rescued, fallbacks = len(decoded.refused), len(decoded.rescued), len(decoded.fallbacks)
    seconds = detecting + time.perf_counter() - t0
    truth = read_truth(manual / "truth.json")
    run, step = [], 0
    for im, det_image, k in zip(ims, the_manual.images, kinds, strict=True):
        step += k != PARTS
        run.append(RunImage(im.name, im.page, im.region, k, step if k != PARTS else None, det_image.detections))
    score = score_detections(truth, run)
    tp, fp, fn = (sum(getattr(t, f) for t in score.classes) for f in ("tp", "fp", "fn"))
    exact, code, note = False, 2, ""
    try:
        graph = build(cat, the_manual)
        steps = {id(t): n for n, t in enumerate(truth.steps, start=1)}
        step_map = {run[j].step: steps[id(truth.images[i])] for i, j in pair_images(truth.images, run)
                    if run[j].step is not None and id(truth.images[i]) in steps}
        exact = compare_units(graph, truth.units, step_map).exact  # type: ignore[arg-type]
        code = 0 if graph.consistent else 1
    except MissingActionError as exc:
        note = exc.message[:60]
    except AtsgError as exc:
        note = exc.message[:60]
    return Outcome(product, seed, mode, len(images), seconds, tp, fp, fn, exact, code, note, refused, rescued,
                   fallbacks)


def training_minutes(models: Path, product: str) -> str:
    path = models / product / "train.json"
    if not path.is_file():
        return f"{product}: no train.json"
    t = json.loads(path.read_text())
    best = max(t["history"], key=lambda e: e["map50"])
    return (f"{product}: final (best) mAP@0.5 {t['best_map50']:.3f} reached at epoch {best['epoch']} after "
            f"{best['seconds'] / 60:.1f} min; {len(t['history'])} epochs, {t['seconds'] / 60:.1f} min in all"
            + (f" ({t['stopped']})" if t.get("stopped") else ""))


def table(outcomes: list[Outcome], modes: list[str]) -> None:
    for product in sorted({o.product for o in outcomes}):
        print(f"\n{product}:")
        rows(outcomes, modes, product)


def rows(outcomes: list[Outcome], modes: list[str], product: str) -> None:
    print(f"{'mode':18s} {'manuals':>7s} {'P':>5s} {'R':>5s} {'exact':>7s} {'exit 0/1/2':>11s} {'images/s':>9s} "
          f"{'x template':>10s}")
    base = None
    for mode in modes:
        got = [o for o in outcomes if o.mode == mode and o.product == product]
        if not got:
            continue
        tp, fp, fn = sum(o.tp for o in got), sum(o.fp for o in got), sum(o.fn for o in got)
        speed = sum(o.images for o in got) / max(1e-9, sum(o.seconds for o in got))
        base = speed if mode == "template" else base
        codes = "/".join(str(sum(o.code == c for o in got)) for c in (0, 1, 2))
        ratio = f"{speed / base:10.1f}" if base else f"{'-':>10s}"
        print(f"{mode:18s} {len(got):7d} {tp / max(1, tp + fp):5.2f} {tp / max(1, tp + fn):5.2f} "
              f"{sum(o.exact for o in got):3d}/{len(got):<3d} {codes:>11s} {speed:9.2f} {ratio}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--products", nargs="+", default=list(PRODUCTS))
    ap.add_argument("--seeds", nargs="+", type=int, default=list(range(100, 120)))
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    ap.add_argument("--models", type=Path, default=Path("out/models"), help="holds PRODUCT/model.onnx")
    ap.add_argument("--train", type=float, default=0.0, help="train missing models first, this many minutes each")
    ap.add_argument("--json", type=Path, help="also write every outcome here")
    ap.add_argument("--cache", type=Path, help="keep the detections here, and read them back on a later run")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    for product in args.products:
        if args.train > 0 and not (args.models / product / "model.onnx").is_file():
            train(product, args.models, args.train)
    outcomes: list[Outcome] = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            for product in args.products:
                manual = synth(product, seed, args.cache or Path(tmp))
                for mode in args.modes:
                    model = args.models / product / "model.onnx"
                    if mode.startswith("trained") and not model.is_file():
                        continue
                    o = measure(product, seed, mode, manual, model, args.cache)
                    outcomes.append(o)
                    print(f"{product} seed {seed} {mode}: P {o.tp / max(1, o.tp + o.fp):.2f} "
                          f"R {o.tp / max(1, o.tp + o.fn):.2f}, ATSG {'exact' if o.exact else 'differs'}, "
                          f"exit {o.code}, "
                          f"{o.images / max(1e-9, o.seconds):.2f} images/s"
                          + (f", decoding refused {o.refused}, rescued {o.rescued}, greedy in {o.fallbacks}"
                             if mode.endswith("+decoding") else "") + (f" ({o.note})" if o.note else ""),
                          flush=True)
            table(outcomes, args.modes)
    for product in args.products:
        print(training_minutes(args.models, product))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps([o.__dict__ for o in outcomes], indent=1) + "\n")


if __name__ == "__main__":
    main()
