"""Tiny hand-made catalogs and manuals for testing one rule at a time."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from atsg.catalog import Catalog, parse_catalog
from atsg.model import Detection, Image, Manual

# A small flat-pack cabinet: rank decides the main, one fastener, a "*" rule for fasteners.
CABINET: dict[str, Any] = {
    "product": "cabinet",
    "parts": {
        "side": {"role": "body", "rank": 5, "count": 2, "hand": "gripper"},
        "top": {"role": "body", "rank": 4, "count": 1, "hand": "gripper"},
        "shelf": {"role": "body", "rank": 3, "count": 2, "hand": "gripper"},
        "door": {"role": "body", "rank": 2, "count": 1, "hand": "gripper"},
        "screw": {"role": "fastener", "rank": 9, "count": 4, "hand": "driver"},
    },
    "actions": [
        {"main": "*", "part": "*", "motion": "place"},
        {"main": "*", "part": "screw", "motion": "screw"},
        {"main": "side", "part": "*", "motion": "attach"},
        {"main": "side", "part": "door", "motion": "hinge"},
    ],
}


def catalog(**changes: Any) -> Catalog:
    """Return the cabinet catalog with top-level keys replaced (``parts=...``, ``regroup=False``)."""
    return parse_catalog({**CABINET, **changes})


def manual(*images: str | list[str]) -> Manual:
    """Return a manual of step images, each given as space-separated labels or a list of labels."""
    out = []
    for i, labels in enumerate(images):
        names = labels.split() if isinstance(labels, str) else labels
        out.append(Image(f"step-{i + 1}", tuple(Detection(n) for n in names)))
    return Manual(tuple(out))


def repeated(m: Manual, **repeats: int) -> Manual:
    """Return ``m`` with images marked "Nx": ``repeated(m, step_2=2)`` does image step-2 twice."""
    marks = {name.replace("_", "-"): n for name, n in repeats.items()}
    assert marks.keys() <= {im.name for im in m.images}, marks
    return Manual(tuple(replace(im, repeat=marks.get(im.name, 1)) for im in m.images), m.source)
