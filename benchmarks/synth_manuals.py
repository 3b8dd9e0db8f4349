"""Consistent synthetic detection manuals of any size, for the build benchmark.

:func:`synthesize` draws a product as a tree: its leaves are **modules** (a frame with sides, shelves,
slats, legs, a top and a door, each module with its own part types, as a flat-pack product has many
distinct panels), its inner nodes are larger assemblies that take up to four sub-assemblies, two per
merge image, and the root is the product's chassis. Fasteners (screws, dowels, cam locks, bolts, nails)
are shared types with large counts. The images walk the tree depth first, so sub-assemblies are built
separately (while their parent waits, live) and merged later. Each module's eight images exercise the
method's rules:

    1  frame + 2 sides (new) + 8 screws              the first unit of a chain; fasteners after bodies
    2  8 dowels only                                 fastener-only image: fastens what was just built
    3  frame + shelf + 6 slats + 6 cam locks         occlusion: the sides are not drawn
    4  frame + 1 side + 3 legs + 8 screws            one side seen again (incorporated), 3 of 4 legs
    5  frame + 4 legs + top + 8 screws               the 4th leg, drawn late beside a new type: regrouped
    6  frame + door (+ an inset repeat) + 6 screws + 4 nails
    7  8 screws only (+ a duplicated screw)          fastener-only image
    8  frame + shelf + a second shelf + 8 screws     an operation repeated on purpose: not regrouped

A merge image shows the parent, its two children's mains (or, for some, only a visible part of the child:
present through step 2) and 4 bolts per child. The very first step image shows the chassis alone: a lone
part that waits. False detections (an inset repeat of a door, a duplicated screw, both scoring low) are
removed by the count check, and some modules leave one dowel undetected, which the count check adds.
Fastener-only pages pad the manual to the exact number of images. About 10 part instances per image.

Everything is drawn from ``random.Random(seed)``; nothing is read or written at import.
"""

from __future__ import annotations

import json
import random
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from atsg.catalog import Catalog, parse_catalog
from atsg.io.detections import dump_detections
from atsg.model import Detection, Image, ImageKind, Manual

BRANCHING = 4  # sub-assemblies per inner assembly
PER_MERGE = 2  # sub-assemblies joined per merge image
MODULE_IMAGES = 8

# The shared fastener types: name -> (hand, motion).
FASTENERS: dict[str, tuple[str, str]] = {
    "screw": ("screwdriver", "screw"),
    "dowel": ("mallet", "insert"),
    "cam_lock": ("hex_key", "lock"),
    "bolt": ("wrench", "bolt"),
    "nail": ("hammer", "nail"),
}
# Per-module body types: suffix -> rank inside the module (the frame outranks every panel).
MODULE_PARTS: dict[str, int] = {"frame": 100, "side": 50, "top": 45, "shelf": 40, "door": 35, "leg": 30, "slat": 20}
LEVEL_RANK = 100  # an inner assembly of level L ranks 100 + 100 * L


@dataclass(slots=True)
class _Node:
    """A node of the product tree: a module (no children) or an inner assembly."""

    name: str
    level: int
    children: list[_Node] = field(default_factory=list)

    @property
    def merges(self) -> int:
        return -(-len(self.children) // PER_MERGE)


@dataclass(frozen=True, slots=True)
class Synthetic:
    """A generated manual with its catalog, and what a correct build must report about it."""

    catalog: Catalog
    manual: Manual
    catalog_yaml: str
    parts: int  # part instances in the finished product (sum of the catalog's counts)
    detections: int
    modules: int
    false_detections: int  # the count check must remove exactly these
    undetected: int  # and add exactly these
    main: str  # the finished product's main type

    def write(self, folder: str | Path) -> tuple[Path, Path]:
        """Write ``catalog.yaml`` and ``detections.json`` into ``folder``; return their paths."""
        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        cat, det = out / "catalog.yaml", out / "detections.json"
        cat.write_text(self.catalog_yaml, encoding="utf-8")
        det.write_text(json.dumps(dump_detections(self.manual), separators=(",", ":")), encoding="utf-8")
        return cat, det


def _tree(modules: int) -> _Node:
    """Return the product tree over ``modules`` leaves; the root is always an inner node."""
    level = [_Node(f"m{k}", 0) for k in range(modules)]
    depth = 0
    while len(level) > 1 or depth == 0:
        depth += 1
        level = [_Node(f"a{depth}_{k // BRANCHING}", depth, level[k:k + BRANCHING])
                 for k in range(0, len(level), BRANCHING)]
    root = level[0]
    root.name = "chassis"
    return root


def _inner(node: _Node) -> list[_Node]:
    out = [node] if node.children else []
    for c in node.children:
        out.extend(_inner(c))
    return out


def _base_images(modules: int) -> int:
    """Step images of a manual with ``modules`` modules and no padding (the lone chassis image included)."""
    return MODULE_IMAGES * modules + sum(n.merges for n in _inner(_tree(modules))) + 1


def modules_for(images: int) -> int:
    """Return the most modules whose manual fits in ``images`` step images."""
    if images < _base_images(1):
        raise ValueError(f"a synthetic manual needs at least {_base_images(1)} images")
    m = max(1, int(images / (MODULE_IMAGES + 0.5)))
    while m > 1 and _base_images(m) > images:
        m -= 1
    while _base_images(m + 1) <= images:
        m += 1
    return m


class _Writer:
    """Accumulates images, the true part counts and the expected corrections."""

    def __init__(self, rng: random.Random, boxes: bool) -> None:
        self.rng = rng
        self.boxes = boxes
        self.images: list[Image] = []
        self.truth: Counter[str] = Counter()
        self.false = 0
        self.undetected = 0
        self.dets = 0

    def det(self, label: str, *, new: bool = False, false: bool = False) -> Detection:
        """One detection; ``new`` counts it as a real part of the product, ``false`` as a false one."""
        rng = self.rng
        if new:
            self.truth[label] += 1
        if false:
            self.false += 1
        score = round(rng.uniform(0.2, 0.45) if false else rng.uniform(0.6, 1.0), 3)
        box = None
        if self.boxes:
            x, y = rng.randrange(0, 900), rng.randrange(0, 1300)
            box = (float(x), float(y), float(x + rng.randrange(10, 100)), float(y + rng.randrange(10, 100)))
        return Detection(label, score, box)

    def image(self, name: str, dets: list[Detection], kind: str = "step") -> None:
        self.images.append(Image(name, tuple(dets), ImageKind(kind)))
        if kind == "step":
            self.dets += len(dets)

    def fasteners(self, label: str, n: int) -> list[Detection]:
        return [self.det(label, new=True) for _ in range(n)]


def _module(w: _Writer, node: _Node, k: int, pads: int) -> None:
    """The images of module ``k`` (see the module docstring), then ``pads`` fastener-only pages."""
    p = node.name
    frame, side, top, shelf, door, leg, slat = (f"{p}_{s}" for s in MODULE_PARTS)
    d, f = w.det, w.fasteners
    w.image(f"{p}-1", [d(frame, new=True), d(side, new=True), d(side, new=True), *f("screw", 8)])
    dowels = f("dowel", 8)
    if k % 4 == 0:  # one dowel left undetected: it is in the product (counted), the count check adds it
        dowels.pop()
        w.undetected += 1
    w.image(f"{p}-2", dowels)
    w.image(f"{p}-3", [d(frame), d(shelf, new=True), *(d(slat, new=True) for _ in range(6)), *f("cam_lock", 6)])
    w.image(f"{p}-4", [d(frame), d(side), *(d(leg, new=True) for _ in range(3)), *f("screw", 8)])
    w.image(f"{p}-5", [d(frame), d(leg), d(leg), d(leg), d(leg, new=True), d(top, new=True), *f("screw", 8)])
    doors = [d(door, new=True)]
    if k % 3 == 0:  # the inset repeats the door
        doors.append(d(door, false=True))
    w.image(f"{p}-6", [d(frame), *doors, *f("screw", 6), *f("nail", 4)])
    screws = f("screw", 8)
    if k % 5 == 0:  # a screw detected twice
        screws.insert(w.rng.randrange(len(screws)), d("screw", false=True))
    w.image(f"{p}-7", screws)
    w.image(f"{p}-8", [d(frame), d(shelf), d(shelf, new=True), *f("screw", 8)])
    for j in range(pads):
        w.image(f"{p}-pad-{j + 1}", f("screw", 8))


def _mains(node: _Node) -> tuple[str, str]:
    """The main type of ``node`` and the type of a part it holds that a merge image may show."""
    if not node.children:
        return f"{node.name}_frame", f"{node.name}_top"
    return node.name, _mains(node.children[0])[0]


def _emit(w: _Writer, node: _Node, pads: list[int], counter: list[int]) -> None:
    """The images of ``node``'s subtree, depth first: build two children, merge them, and so on."""
    if not node.children:
        k = counter[0]
        counter[0] += 1
        _module(w, node, k, pads[k])
        return
    for m in range(node.merges):
        pair = node.children[m * PER_MERGE:(m + 1) * PER_MERGE]
        for child in pair:
            _emit(w, child, pads, counter)
        first = m == 0 and node.name != "chassis"  # the chassis was laid out alone in the first image
        dets = [w.det(node.name, new=first)]
        for c, child in enumerate(pair):
            main, visible = _mains(child)
            hidden_main = (counter[0] + c) % 3 == 0  # only a visible part shows the child is there
            dets.extend([w.det(visible)] if hidden_main else [w.det(main), w.det(visible)])
        dets.extend(w.fasteners("bolt", 4 * len(pair)))
        w.image(f"{node.name}-merge-{m + 1}", dets)


def _catalog_yaml(product: str, ranks: dict[str, tuple[str, int, str]], truth: Counter[str]) -> str:
    lines = [f"# Synthetic manual: {product} (benchmarks/synth_manuals.py)", f"product: {product}", "parts:"]
    for name, (role, rank, hand) in ranks.items():
        lines.append(f"  {name}: {{role: {role}, rank: {rank}, count: {truth[name]}, hand: {hand}}}")
    lines.append("actions:")
    for name, (_, motion) in FASTENERS.items():
        lines.append(f'  - {{main: "*", part: {name}, motion: {motion}}}')
    lines.append('  - {main: chassis, part: "*", motion: mount}')
    lines.append('  - {main: "*", part: "*", motion: place}')
    return "\n".join(lines) + "\n"


def synthesize(images: int, seed: int = 0, *, boxes: bool = True) -> Synthetic:
    """Return a consistent synthetic manual of exactly ``images`` step images (at least 10), and its catalog.

    The manual opens with a parts page (skipped by the method). Deterministic for a given ``seed``.
    """
    modules = modules_for(images)
    root = _tree(modules)
    rng = random.Random(seed)
    w = _Writer(rng, boxes)
    spare = images - _base_images(modules)
    pads = [spare // modules + (1 if k < spare % modules else 0) for k in range(modules)]

    w.image("parts-list", [w.det("chassis"), w.det("screw"), w.det("bolt")], kind="parts")
    w.image("chassis", [w.det("chassis", new=True)])
    _emit(w, root, pads, [0])

    ranks: dict[str, tuple[str, int, str]] = {}
    for node in sorted(_inner(root), key=lambda n: (-n.level, n.name)):
        ranks[node.name] = ("body", LEVEL_RANK * (node.level + 1), "hoist")
    for k in range(modules):
        for suffix, rank in MODULE_PARTS.items():
            ranks[f"m{k}_{suffix}"] = ("body", rank, "gripper")
    for name, (hand, _) in FASTENERS.items():
        ranks[name] = ("fastener", 1, hand)
    text = _catalog_yaml(f"synthetic-{images}", ranks, w.truth)

    import yaml  # only here: importing this module stays cheap

    catalog = parse_catalog(yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)))
    manual = Manual(tuple(w.images), f"synthetic manual, {images} images, seed {seed}")
    parts = sum(p.count for p in catalog.parts)
    return Synthetic(catalog, manual, text, parts, w.dets, modules, w.false, w.undetected, "chassis")


def generate(images: int, seed: int = 0) -> tuple[Catalog, Manual]:
    """Return the catalog and manual of :func:`synthesize`."""
    s = synthesize(images, seed)
    return s.catalog, s.manual
