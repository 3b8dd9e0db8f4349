"""The manuals of ``benchmarks/robustness.py`` as a perfect detector reads them, and their perturbation.

A :class:`Case` is one manual (a bundled ``atsg synth`` product drawn at a low dpi, or a
``benchmarks/synth_manuals.py`` manual) with each detection's fate in the truth build; :func:`perturb`
drops and adds detections as that script's docstring says, and tells which of the conditions C1-C4 the
drops still meet.
"""

from __future__ import annotations

import hashlib
import json
import random
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script: make `benchmarks.` importable

from atsg import build  # noqa: E402
from atsg.catalog import Catalog, parse_catalog  # noqa: E402
from atsg.eval.units import UnitKey  # noqa: E402
from atsg.io.detections import parse_detections  # noqa: E402
from atsg.model import Atsg, Detection, Fate, Image, ImageKind, Manual  # noqa: E402
from benchmarks.synth_manuals import synthesize as synth_modules  # noqa: E402

DROPS = (0.0, 0.1, 0.2, 0.3, 0.5)
FALSES = (0.0, 0.1, 0.2)
PRODUCTS = ("office-chair", "stool", "bookshelf")
FAMILIES = (*PRODUCTS, "modules")
LEVELS = ("C1 breaks", "C1 holds", "C2 holds", "C3 holds", "C4 holds")
MODULE_SIZE = (1000.0, 1400.0)  # synth_manuals draws its boxes in about this much
SYNTH = ROOT / "src" / "atsg" / "synth"
Size = tuple[float, float]


@dataclass(frozen=True, slots=True)
class Case:
    """One manual as a perfect detector reads it: its step images (detections with boxes), each image's
    size, what the truth build made of each detection (its fate and the instance or assembly root it
    stands for), and the true units."""

    family: str
    name: str
    catalog: Catalog
    images: tuple[Image, ...]
    sizes: tuple[Size, ...]
    fates: tuple[tuple[tuple[Fate, int], ...], ...]
    truth: tuple[UnitKey, ...]
    baseline_exact: bool  # the unperturbed truth builds exactly the true units


@dataclass(frozen=True, slots=True)
class Faults:
    true_score: tuple[float, float] = (0.5, 1.0)
    false_score: tuple[float, float] = (0.25, 0.75)
    false_types: str = "catalog"  # or "image": the types the image truly shows


def _units(graph: Atsg) -> tuple[UnitKey, ...]:
    return tuple((u.image, u.motion, u.main, u.part) for u in graph.units)


def make_case(family: str, name: str, catalog: Catalog, manual: Manual, truth: Iterable[UnitKey],
              sizes: tuple[Size, ...]) -> Case:
    """Return the case of ``manual`` (its step images only); the fates come from the truth build."""
    steps = manual.steps
    graph = build(catalog, Manual(steps))
    fates = tuple(tuple((r.fate, r.instance) for r in rec.detections) for rec in graph.images)
    want = tuple(truth)
    return Case(family, name, catalog, steps, sizes, fates, want, _units(graph) == want)


def _synth_key(product: Path, seed: int, dpi: int) -> str:
    h = hashlib.sha256()
    for p in sorted(SYNTH.glob("*.py")):
        h.update(p.read_bytes())
    h.update(product.read_bytes())
    h.update(f"{seed}:{dpi}".encode())
    return h.hexdigest()[:16]


def synth_case(product: str, seed: int, dpi: int, cache: Path) -> Case:
    """Return the ``atsg synth`` manual of ``product`` at ``seed``: drawn once at ``dpi`` (visibility
    comes from the renderer), then read from ``cache``."""
    from atsg.synth import bundled_products

    src = bundled_products()[product]
    path = cache / f"{product}-{seed}-{dpi}-{_synth_key(src, seed, dpi)}.json"
    if path.exists():
        data = json.loads(path.read_text(encoding="utf-8"))
    else:
        from atsg.synth import read_product, synthesize, truth_detections
        from atsg.synth.truth import catalog_data

        m = synthesize(read_product(src), seed=seed, dpi=dpi)
        dims = [[pl.region[2] - pl.region[0], pl.region[3] - pl.region[1]] for pl in m.images if pl.kind == "step"]
        data = {"catalog": catalog_data(m, {}), "detections": truth_detections(m), "units": [list(u) for u in m.units],
                "sizes": dims}
        cache.mkdir(parents=True, exist_ok=True)
        for stale in cache.glob(f"{product}-{seed}-{dpi}-*.json"):  # drawn by an older generator
            stale.unlink()
        part = path.with_suffix(".part")
        part.write_text(json.dumps(data), encoding="utf-8")
        part.replace(path)
    catalog = parse_catalog(data["catalog"])
    manual = parse_detections(data["detections"], catalog)
    units = ((int(u[0]), str(u[1]), str(u[2]), str(u[3])) for u in data["units"])
    sizes = tuple((float(w), float(h)) for w, h in data["sizes"])
    return make_case(product, f"{product}/{seed}", catalog, manual, units, sizes)


def modules_case(seed: int) -> Case:
    """Return a ``benchmarks/synth_manuals.py`` manual of 10 to 26 images without its planted false
    detections (the only ones scoring under 0.5); its true units are the build of the manual as planted."""
    s = synth_modules(random.Random(f"modules:{seed}").randint(10, 26), seed)
    truth = _units(build(s.catalog, s.manual))
    clean = Manual(tuple(Image(im.name, tuple(d for d in im.detections if d.score >= 0.5), im.kind)
                         for im in s.manual.steps))
    return make_case("modules", f"modules/{seed}", s.catalog, clean, truth, (MODULE_SIZE,) * len(clean.images))


def _level(case: Case, gone: set[int]) -> int:
    """Return how many of the nested conditions C1..C4 the dropped detections ``gone`` (flat indices) meet."""
    last: dict[str, int] = {}  # the last image that joins or shows each type
    for image, _, _, part in case.truth:
        last[part] = max(last.get(part, 0), image)
    for i, im in enumerate(case.images, start=1):
        for d in im.detections:
            last[d.label] = max(last.get(d.label, 0), i)
    met = [True] * 4
    k = 0
    for i, (im, fates) in enumerate(zip(case.images, case.fates, strict=True), start=1):
        shown: set[str] = set()
        kept: set[str] = set()
        seen: set[int] = set()  # assemblies the image shows, and those it still sees
        still: set[int] = set()
        for d, (fate, ref) in zip(im.detections, fates, strict=True):
            dropped = k in gone
            k += 1
            if fate is Fate.NEW:
                shown.add(d.label)
                if not dropped:
                    kept.add(d.label)
                elif last[d.label] > i:
                    met[3] = False
            else:
                seen.add(ref)
                if not dropped:
                    still.add(ref)
        met[0] &= bool(kept) or not shown
        met[1] &= shown <= kept
        met[2] &= seen <= still
    level = 0
    while level < 4 and met[level]:
        level += 1
    return level


def perturb(case: Case, drop: float, false: float, faults: Faults, rng: random.Random) -> tuple[Manual, int]:
    """Return ``case`` as a faulty detector reads it, and how many of C1..C4 its drops meet."""
    n = sum(len(im.detections) for im in case.images)
    gone = set(rng.sample(range(n), round(drop * n)))
    shapes: dict[str, list[Size]] = {}
    out: list[list[Detection]] = []
    k = 0
    for im in case.images:
        kept: list[Detection] = []
        for d in im.detections:
            if d.box is not None:
                shapes.setdefault(d.label, []).append((d.box[2] - d.box[0], d.box[3] - d.box[1]))
            if k not in gone:
                kept.append(Detection(d.label, round(rng.uniform(*faults.true_score), 3), d.box))
            k += 1
        out.append(kept)
    for _ in range(round(false * n)):
        i = rng.randrange(len(out))
        own = sorted({d.label for d in case.images[i].detections})
        label = rng.choice(own if faults.false_types == "image" and own else case.catalog.names)
        w, h = case.sizes[i]
        bw, bh = rng.choice(shapes[label]) if label in shapes else (rng.uniform(0.05, 0.25) * w,
                                                                     rng.uniform(0.05, 0.25) * h)
        x, y = rng.uniform(0.0, max(0.0, w - bw)), rng.uniform(0.0, max(0.0, h - bh))
        box = (round(x, 1), round(y, 1), round(x + bw, 1), round(y + bh, 1))
        out[i].insert(rng.randint(0, len(out[i])), Detection(label, round(rng.uniform(*faults.false_score), 3), box))
    images = tuple(Image(im.name, tuple(d), ImageKind.STEP) for im, d in zip(case.images, out, strict=True))
    return Manual(images, f"{case.name} with {drop:.0%} dropped, {false:.0%} false"), _level(case, gone)
