"""The one shared corpus of named example manuals that every test draws on.

Each entry names a catalog and a detections file under ``examples/``; :func:`load` and :func:`built`
cache what they read and build, so many tests can share one example cheaply (values are frozen).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import atsg
from atsg.catalog import Catalog
from atsg.model import Atsg, Manual

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
REFERENCE = ROOT.parent / "shared" / "reference" / "office-chair"


@dataclass(frozen=True, slots=True)
class Example:
    catalog: Path
    detections: Path


CORPUS: dict[str, Example] = {
    "office-chair": Example(EXAMPLES / "office-chair/catalog.yaml", EXAMPLES / "office-chair/detections-yolo.json"),
    "office-chair-undetected": Example(EXAMPLES / "office-chair/catalog.yaml",
                                       EXAMPLES / "office-chair/detections-undetected.json"),
    "color-box": Example(EXAMPLES / "color-box/catalog.yaml", EXAMPLES / "color-box/detections.json"),
    "steel-rack": Example(EXAMPLES / "steel-rack/catalog.yaml", EXAMPLES / "steel-rack/detections.json"),
    # The generated chair manual's ground truth (what a perfect detector would report).
    "office-chair-synth": Example(EXAMPLES / "office-chair-manual/catalog.yaml",
                                  EXAMPLES / "office-chair-manual/truth-detections.json"),
}


@cache
def load(name: str) -> tuple[Catalog, Manual]:
    """Return the catalog and manual of the named example."""
    ex = CORPUS[name]
    catalog = atsg.load_catalog(ex.catalog)
    return catalog, atsg.load_detections(ex.detections, catalog)


@cache
def built(name: str) -> Atsg:
    """Return the ATSG of the named example."""
    catalog, manual = load(name)
    return atsg.build(catalog, manual)
