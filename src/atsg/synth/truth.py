"""The ground truth of a generated manual, as JSON values, and the catalog that goes with it.

``truth.json`` (schema ``atsg-truth/1``)::

    {"schema": "atsg-truth/1", "product": ..., "seed": 0, "dpi": 150,
     "images": [{"image": "step-1", "page": 2, "region": [x1, y1, x2, y2], "kind": "step",
                 "objects": [{"label": "screw", "box": [x1, y1, x2, y2], "visible": true,
                              "inset": false, "mounted": false}]}],
     "units": [[1, "place", "seat", "seat_plate"], ...]}

``region`` is in page pixels; an object's ``box`` is in its instruction image's own pixels (relative to
the region) and bounds what shows of the part. ``visible`` marks what a detector should report: at
least 35% of the part shows, and it is not an inserted fastener, of which only the head is drawn.
``inset`` marks the repeat of a part inside a detail box (not a part of its own: the paper's false
detections). ``mounted`` marks parts an assembly already holds. ``units`` are the true units
``[step image (1-based), motion, main, part]`` in execution order; the detections of the visible,
non-inset objects (:func:`truth_detections`) build exactly these with the method, save where the
method cannot know (a part that no image shows is added by the count check after the last unit of
its type, which is right only when that is where it belongs).
"""

from __future__ import annotations

from typing import Any

from PIL import Image as PILImage

from ..io.detections import dump_detections
from ..model import Detection, Image, ImageKind, Manual
from .manual import SynthManual

SCHEMA = "atsg-truth/1"


def image_names(m: SynthManual) -> list[str]:
    """Return the name of each instruction image: ``parts`` for the parts list, ``step-N`` for steps."""
    names, n = [], 0
    for pl in m.images:
        if pl.kind == "parts":
            names.append("parts")
        else:
            n += 1
            names.append(f"step-{n}")
    return names


def truth_json(m: SynthManual) -> dict[str, Any]:
    """Return the ``truth.json`` value of ``m``."""
    images = []
    for name, pl in zip(image_names(m), m.images, strict=True):
        images.append({
            "image": name, "page": pl.page, "region": list(pl.region), "kind": pl.kind,
            "objects": [{"label": o.label, "box": list(o.box), "visible": o.visible, "inset": o.inset,
                         "mounted": o.mounted} for o in pl.objects],
        })
    return {"schema": SCHEMA, "product": m.product, "seed": m.seed, "dpi": m.dpi, "images": images,
            "units": [list(u) for u in m.units]}


def truth_manual(m: SynthManual) -> Manual:
    """Return what a perfect detector reports: the visible, non-inset parts of every image, with boxes."""
    images = []
    for name, pl in zip(image_names(m), m.images, strict=True):
        dets = tuple(Detection(o.label, 1.0, o.box) for o in pl.objects if o.visible and not o.inset)
        images.append(Image(name, dets, ImageKind(pl.kind)))
    return Manual(tuple(images), f"ground truth of the synthetic {m.product} manual (seed {m.seed})")


def truth_detections(m: SynthManual) -> dict[str, Any]:
    """Return :func:`truth_manual` as a detections file value."""
    return dump_detections(truth_manual(m))


def catalog_data(m: SynthManual, templates: dict[str, str]) -> dict[str, Any]:
    """Return the catalog of ``m`` as a YAML-ready mapping; ``templates`` maps a type to its template's path
    (relative to the catalog file)."""
    parts: dict[str, Any] = {}
    for p in m.catalog.parts:
        entry: dict[str, Any] = {"role": p.role.value, "rank": p.rank, "count": p.count, "hand": p.hand}
        if p.aliases:
            entry["aliases"] = list(p.aliases)
        if p.name in templates:
            entry["templates"] = [templates[p.name]]
        parts[p.name] = entry
    out: dict[str, Any] = {"product": m.product}
    if not m.catalog.regroup:
        out["regroup"] = False
    out["parts"] = parts
    out["actions"] = [{"main": r.main, "part": r.part, "motion": r.motion} for r in m.catalog.actions]
    return out


def template_images(m: SynthManual) -> dict[str, PILImage.Image]:
    """Return each part's template: its drawing cut from the parts-list page."""
    out = {}
    for name, (page, box) in m.templates.items():
        x1, y1, x2, y2 = (round(v) for v in box)
        out[name] = m.pages[page - 1].crop((x1, y1, x2, y2))
    return out
