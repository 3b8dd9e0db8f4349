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


# A stool whose two side frames are each built from a frame and two legs ("2x"), then joined to a seat.
STOOL: dict[str, Any] = {
    "product": "stool",
    "parts": {
        "seat": {"role": "body", "rank": 5, "count": 1, "hand": "gripper"},
        "frame": {"role": "body", "rank": 4, "count": 2, "hand": "gripper"},
        "leg": {"role": "body", "rank": 3, "count": 4, "hand": "gripper"},
        "rung": {"role": "body", "rank": 2, "count": 2, "hand": "gripper"},
        "screw": {"role": "fastener", "rank": 1, "count": 8, "hand": "driver"},
    },
    "actions": [{"main": "*", "part": "*", "motion": "insert"}, {"main": "*", "part": "screw", "motion": "screw"}],
}


# A stool without a '*'/'*' rule: only the joins listed are known (a tag goes on the ring, never on the seat).
RULED_STOOL: dict[str, Any] = {
    "product": "stool",
    "parts": {
        "seat": {"role": "body", "rank": 4, "count": 1, "hand": "gripper"},
        "leg": {"role": "body", "rank": 3, "count": 4, "hand": "gripper"},
        "ring": {"role": "body", "rank": 2, "count": 1, "hand": "gripper"},
        "tag": {"role": "body", "rank": 1, "count": 1, "hand": "gripper"},
        "screw": {"role": "fastener", "rank": 1, "count": 4, "hand": "driver"},
    },
    "actions": [
        {"main": "seat", "part": "leg", "motion": "insert"},
        {"main": "seat", "part": "ring", "motion": "place"},
        {"main": "ring", "part": "tag", "motion": "stick"},
        {"main": "*", "part": "screw", "motion": "screw"},
    ],
}


def stool(**counts: int) -> Catalog:
    """The stool catalog with the given counts (a count of 0 leaves the type out)."""
    parts = {name: {**p, "count": counts.get(name, p["count"])} for name, p in STOOL["parts"].items()
             if counts.get(name, 1) > 0}
    actions = [a for a in STOOL["actions"] if a["part"] in parts or a["part"] == "*"]
    return parse_catalog({**STOOL, "parts": parts, "actions": actions})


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
