"""Hypothesis strategies for the builder's property tests (tests/test_properties.py).

* :func:`catalog_dicts` / :func:`catalogs`: catalogs as loaded YAML (optionally with one fault) or parsed.
* :func:`manuals` / :func:`detection_documents`: random detection sequences over a catalog, as a
  :class:`~atsg.model.Manual` or as a detections-file JSON value (aliases, parts pages, empty images).
* :func:`noisy`: drops, duplicates, false labels, moved detections and extra images over a manual.

True manuals, whose result the spec fixes, are drawn by tests/true_manuals.py.
"""

from __future__ import annotations

import copy
from typing import Any

from hypothesis import strategies as st

from atsg.catalog import Catalog, parse_catalog
from atsg.model import Box, Detection, Image, ImageKind, Manual

BODY_NAMES = ("base", "seat", "frame", "shelf", "leg", "panel")
FASTENER_NAMES = ("screw", "bolt", "dowel")
HANDS = ("gripper", "wrench", "driver", "suction")
MOTIONS = ("place", "screw", "insert", "press")

# One fault a hand-written catalog may carry; parse_catalog must reject each with a CatalogError.
FAULTS = ("count-zero", "count-negative", "count-missing", "rank-str", "unknown-rule-type", "duplicate-rule",
          "alias-collision", "star-part", "no-actions", "extra-key", "no-parts", "role-bad", "hand-empty")

scores = st.floats(0.0, 1.0, allow_nan=False)
min_scores = st.one_of(st.just(0.0), scores)


@st.composite
def boxes(draw: st.DrawFn) -> Box:
    """A valid box [x1, y1, x2, y2] with x1 <= x2 and y1 <= y2."""
    x1, x2 = sorted(draw(st.lists(st.floats(0, 1000, allow_nan=False), min_size=2, max_size=2)))
    y1, y2 = sorted(draw(st.lists(st.floats(0, 1000, allow_nan=False), min_size=2, max_size=2)))
    return (x1, y1, x2, y2)


def rule(main: str, part: str, motion: str) -> dict[str, str]:
    return {"main": main, "part": part, "motion": motion}


@st.composite
def catalog_dicts(draw: st.DrawFn, faulty: bool = False, star: bool | None = None) -> dict[str, Any]:
    """A catalog as loaded YAML: up to 6 types, ranks that may tie, counts 1..4, aliases, rules.

    ``star`` forces the ``*``/``*`` rule in (True) or out (False); None draws it. ``faulty`` adds at
    most one fault from :data:`FAULTS` (sometimes none), so the value may be invalid.
    """
    names = draw(st.lists(st.sampled_from(BODY_NAMES + FASTENER_NAMES), min_size=1, max_size=6, unique=True))
    parts: dict[str, Any] = {}
    for name in names:
        entry: dict[str, Any] = {
            "role": draw(st.sampled_from(("body", "fastener"))),
            "rank": draw(st.integers(-2, 9)),
            "count": draw(st.integers(1, 4)),
            "hand": draw(st.sampled_from(HANDS)),
        }
        aliases = draw(st.lists(st.sampled_from((f"{name.upper()}", f"{name[0].upper()}. {name}")), unique=True))
        if aliases:
            entry["aliases"] = aliases
        parts[name] = entry
    pairs = draw(st.lists(st.tuples(st.sampled_from(("*", *names)), st.sampled_from(("*", *names))),
                          unique=True, max_size=6))
    if star is None:
        star = draw(st.booleans())
    pairs = [p for p in pairs if p != ("*", "*")]
    actions = [rule(m, p, draw(st.sampled_from(MOTIONS))) for m, p in pairs]
    if star:
        actions.insert(draw(st.integers(0, len(actions))), rule("*", "*", draw(st.sampled_from(MOTIONS))))
    if not actions:  # an empty list is a schema fault; keep valid catalogs valid
        actions.append(rule(names[0], names[0], "place"))
    data: dict[str, Any] = {"product": "thing", "parts": parts, "actions": actions}
    if draw(st.booleans()):
        data["regroup"] = draw(st.booleans())
    if faulty:
        fault = draw(st.sampled_from((None, *FAULTS)))
        first = parts[names[0]]
        match fault:
            case "count-zero":
                first["count"] = 0
            case "count-negative":
                first["count"] = -draw(st.integers(1, 5))
            case "count-missing":
                del first["count"]
            case "rank-str":
                first["rank"] = "high"
            case "unknown-rule-type":
                actions.append(rule("gizmo", names[0], "place"))
            case "duplicate-rule":
                actions.append(dict(actions[0]))
            case "alias-collision":
                first["aliases"] = [*first.get("aliases", []), draw(st.sampled_from(("*", *names)))]
                if len(names) == 1 and first["aliases"][-1] == names[0]:
                    first["aliases"][-1] = "*"  # an alias equal to its own name is harmless, not a fault
                if first["aliases"][-1] == "*":
                    data["parts"]["*"] = dict(first)
            case "star-part":
                data["parts"]["*"] = dict(first)
            case "no-actions":
                data["actions"] = []
            case "extra-key":
                data["colour"] = "red"
            case "no-parts":
                data["parts"] = {}
            case "role-bad":
                first["role"] = "glue"
            case "hand-empty":
                first["hand"] = ""
    return data


def catalogs(star: bool | None = None) -> st.SearchStrategy[Catalog]:
    """Valid catalogs, through :func:`atsg.catalog.parse_catalog`."""
    return catalog_dicts(star=star).map(parse_catalog)


@st.composite
def detections(draw: st.DrawFn, labels: tuple[str, ...]) -> Detection:
    return Detection(draw(st.sampled_from(labels)), draw(st.one_of(st.just(1.0), scores)),
                     draw(st.one_of(st.none(), boxes())))


@st.composite
def manuals(draw: st.DrawFn, catalog: Catalog, max_images: int = 7, max_detections: int = 9) -> Manual:
    """Random detection sequences over ``catalog``'s types: parts pages, empty images, any order."""
    images: list[Image] = []
    for i in range(draw(st.integers(0, max_images)) or draw(st.integers(0, max_images))):
        kind = draw(st.sampled_from((ImageKind.STEP,) * 4 + (ImageKind.PARTS,)))
        dets = draw(st.lists(detections(catalog.names), max_size=max_detections))
        images.append(Image(f"image-{i + 1}", tuple(dets), kind))
    return Manual(tuple(images), draw(st.sampled_from(("", "random"))))


def det_value(label: str, score: float, box: Box | None) -> Any:
    if score == 1.0 and box is None:
        return label
    out: dict[str, Any] = {"label": label, "score": score}
    if box is not None:
        out["box"] = list(box)
    return out


@st.composite
def detection_documents(draw: st.DrawFn, catalog: Catalog, unknown: bool = False) -> dict[str, Any]:
    """A detections file's JSON value over ``catalog``'s labels (aliases too); ``unknown`` lets a
    label that names no type slip in."""
    labels = catalog.labels + (("gizmo",) if unknown else ())
    images: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(0, 6))):
        image: dict[str, Any] = {"detections": [
            det_value(d.label, d.score, d.box) for d in draw(st.lists(detections(labels), max_size=8))]}
        if draw(st.booleans()):
            image["kind"] = draw(st.sampled_from(("step", "parts")))
        if draw(st.booleans()):
            image["image"] = draw(st.sampled_from(("p1", "step 2", "x")))
        images.append(image)
    return {"images": images}


@st.composite
def noisy(draw: st.DrawFn, manual: Manual, catalog: Catalog) -> Manual:
    """``manual`` with up to 6 faults a detector makes: a miss, a duplicate, a false label, a detection
    moved to another image, a changed score, an inserted empty image or parts page."""
    images = [list(im.detections) for im in manual.images]
    kinds = [im.kind for im in manual.images]
    for _ in range(draw(st.integers(1, 6))):
        fault = draw(st.sampled_from(("drop", "duplicate", "relabel", "extra", "move", "score", "image")))
        if fault == "image" or not any(images):
            at = draw(st.integers(0, len(images)))
            images.insert(at, draw(st.lists(detections(catalog.names), max_size=3)) if draw(st.booleans()) else [])
            kinds.insert(at, draw(st.sampled_from(tuple(ImageKind))))
            continue
        i = draw(st.sampled_from([k for k, im in enumerate(images) if im]))
        k = draw(st.integers(0, len(images[i]) - 1))
        det = images[i][k]
        if fault == "drop":
            del images[i][k]
        elif fault == "duplicate":
            images[i].insert(draw(st.integers(0, len(images[i]))), det)
        elif fault == "relabel":
            images[i][k] = Detection(draw(st.sampled_from(catalog.names)), det.score, det.box)
        elif fault == "extra":
            images[i].insert(k, draw(detections(catalog.names)))
        elif fault == "move":
            del images[i][k]
            j = draw(st.integers(0, len(images) - 1))
            images[j].insert(draw(st.integers(0, len(images[j]))), det)
        else:
            images[i][k] = Detection(det.label, draw(scores), det.box)
    return Manual(tuple(Image(f"image-{n + 1}", tuple(d), kind)
                        for n, (d, kind) in enumerate(zip(images, kinds, strict=True))), manual.source)


# Values a detections file may hold where it should not: each is wrong somewhere in the format, or
# right by a hair (an int score, a zero-area box), or right only to Python (a bool is an int, NaN).
_ODD = st.one_of(st.none(), st.booleans(), st.integers(-2, 2), st.floats(allow_nan=True),
                 st.sampled_from(("", "step", "parts", "seat", "x")), st.builds(list), st.builds(dict),
                 st.builds(dict, label=st.just("seat")))
# ... where a score goes: at the bounds, just past them, or of a type a float must not be
_SCORES = st.sampled_from((0, 1, 0.0, 1.0, -0.0, 1.0000001, -1e-9, True, False, "0.5", float("nan")))
_ODD_SCORES = st.one_of(_SCORES, _SCORES, _ODD)
# ... and where a box goes: the right shape by a hair, or wrong in one way each.
_BOXES = st.sampled_from((
    [0, 0, 1, 1], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0, 2.0], (0.0, 0.0, 1.0, 1.0),
    [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0], [0.0, 0.0, True, 1.0], [0.0, 0.0, float("nan"), 1.0],
    [0.0, 0.0, float("inf"), 1.0], [0.0, 0.0, "1", 1.0])).map(copy.copy)  # each its own: it may be changed
_ODD_BOXES = st.one_of(_BOXES, _BOXES, _ODD)


def _containers(value: Any) -> list[Any]:
    """Every dict and list inside ``value``, ``value`` first."""
    found = [value] if isinstance(value, dict | list) else []
    for child in (value.values() if isinstance(value, dict) else value if isinstance(value, list) else ()):
        found += _containers(child)
    return found


@st.composite
def mangled_documents(draw: st.DrawFn, catalog: Catalog) -> Any:
    """A detections document with up to three values replaced, or keys added: half of the time in one
    detection (where the format has most to check), else in any dict or list of the document. Some
    stay valid, most do not."""
    doc: Any = draw(detection_documents(catalog))
    for _ in range(draw(st.integers(0, 3))):
        if draw(st.integers(0, 20)) == 0:
            return draw(_ODD)  # not even a document
        lists = [im["detections"] for im in _containers(doc)
                 if isinstance(im, dict) and isinstance(im.get("detections"), list) and im["detections"]]
        in_a_detection: bool = draw(st.booleans())
        if lists and in_a_detection:
            dets = draw(st.sampled_from(lists))
            k = draw(st.integers(0, len(dets) - 1))
            det = dets[k] = {"label": dets[k]} if isinstance(dets[k], str) else dets[k]
            if not isinstance(det, dict):
                continue
            key = draw(st.sampled_from(("label", "score", "box", "extra")))
            det[key] = draw(_ODD_BOXES if key == "box" else _ODD_SCORES if key == "score" else _ODD)
            continue
        node = draw(st.sampled_from(_containers(doc)))
        if isinstance(node, dict):
            key = draw(st.sampled_from([*node, "score", "box", "label", "kind", "image", "extra"]))
            node[key] = draw(_ODD_BOXES if key == "box" else _ODD)
        elif node:
            node[draw(st.integers(0, len(node) - 1))] = draw(_ODD)
    return doc
