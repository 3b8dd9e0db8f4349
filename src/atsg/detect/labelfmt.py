"""Detections someone already has, in the common label formats, read into (and written from) ours.

    COCO JSON      {"images": [{id, file_name, width, height}], "annotations": [{image_id, category_id,
                    bbox: [x, y, w, h], score?}], "categories": [{id, name}]}
    YOLO txt       one ``STEM.txt`` per image: ``class cx cy w h [score]`` per line, normalised to 0..1,
                    with the class names in order (classes.txt, data.yaml ``names``)
    labelme JSON   one file per image: {"imagePath", "imageWidth", "imageHeight", "shapes": [{label,
                    points, shape_type}]}; a shape's box is the bounding box of its points

Everything here works on loaded values (no files); labels are resolved through the catalog, and an
unknown one is a one-line :class:`~atsg.errors.DetectorError`. Images are keyed by file stem.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import PurePath
from typing import Any

from ..catalog import Catalog
from ..errors import AtsgError, DetectorError
from ..limits import COORDINATE
from ..model import Box, Detection, Manual


@dataclass(frozen=True, slots=True)
class Labels:
    """The detections of one image; ``normalized`` boxes are fractions of its width and height;
    ``offset`` is where the image lies on its page, when known (a region of an earlier run)."""

    detections: tuple[Detection, ...]
    normalized: bool = False
    offset: tuple[float, float] = (0.0, 0.0)


LabelSet = dict[str, Labels]


def stem(name: str) -> str:
    """Return the key an image is known by: its file name without folders and suffix."""
    return PurePath(name.replace("\\", "/")).stem if "." in PurePath(name).name else PurePath(name).name


def _resolve(catalog: Catalog, label: str, what: str) -> str:
    try:
        return catalog.resolve(label)
    except AtsgError:
        raise DetectorError(f"{what} {label!r} is not a part type or alias of the catalog") from None


def _num(value: Any, where: str) -> float:
    """Return ``value`` as a coordinate or score: a finite number within ``limits.COORDINATE``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise DetectorError(f"{where}: {value!r} is not a number")
    x = float(value)
    if not -COORDINATE <= x <= COORDINATE:  # NaN fails this too
        raise DetectorError(f"{where}: {value!r} is not a finite number within atsg's limit of {COORDINATE:g}")
    return x


def _box(values: Any, where: str) -> list[float]:
    if not isinstance(values, list | tuple) or len(values) != 4:
        raise DetectorError(f"{where}: a box needs 4 numbers")
    return [_num(v, where) for v in values]


# --- COCO -----------------------------------------------------------------------------------------


def parse_coco(data: Any, catalog: Catalog) -> LabelSet:
    """Return the detections of a COCO file per image stem; every category must be a catalog label."""
    if isinstance(data, list):
        raise DetectorError("a COCO results list has no categories; give a COCO file with 'categories'")
    if not isinstance(data, dict) or not isinstance(data.get("annotations"), list):
        raise DetectorError("not a COCO file: no 'annotations' list")
    cats = data.get("categories")
    if not isinstance(cats, list) or not cats:
        raise DetectorError("not a COCO file: no 'categories' list")
    names: dict[Any, str] = {}
    for i, c in enumerate(cats):
        if not isinstance(c, dict) or "id" not in c or not isinstance(c.get("name"), str):
            raise DetectorError(f"categories.{i}: needs an 'id' and a 'name'")
        names[c["id"]] = _resolve(catalog, c["name"], f"COCO category {c['id']}")
    files: dict[Any, str] = {}
    for i, im in enumerate(data.get("images") or []):
        if not isinstance(im, dict) or "id" not in im or not isinstance(im.get("file_name"), str):
            raise DetectorError(f"images.{i}: needs an 'id' and a 'file_name'")
        files[im["id"]] = stem(im["file_name"])
    out: dict[str, list[Detection]] = {name: [] for name in files.values()}
    for i, a in enumerate(data["annotations"]):
        where = f"annotations.{i}"
        if not isinstance(a, dict):
            raise DetectorError(f"{where}: not an object")
        if a.get("category_id") not in names:
            raise DetectorError(f"{where}: category_id {a.get('category_id')!r} is not among the categories")
        if a.get("image_id") not in files:
            raise DetectorError(f"{where}: image_id {a.get('image_id')!r} is not among the images")
        x, y, w, h = _box(a.get("bbox"), where)
        score = min(1.0, max(0.0, _num(a.get("score", 1.0), where)))
        box: Box = (x, y, x + max(0.0, w), y + max(0.0, h))
        out[files[a["image_id"]]].append(Detection(names[a["category_id"]], score, box))
    return {k: Labels(tuple(v)) for k, v in out.items()}


def dump_coco(manual: Manual, sizes: Mapping[str, tuple[int, int]], catalog: Catalog) -> dict[str, Any]:
    """Return ``manual``'s detections as a COCO file (categories in catalog order, ids from 1)."""
    ids = {name: i + 1 for i, name in enumerate(catalog.names)}
    images: list[dict[str, Any]] = []
    annotations: list[dict[str, Any]] = []
    for k, im in enumerate(manual.images, start=1):
        w, h = sizes[im.name]
        images.append({"id": k, "file_name": f"{im.name}.png", "width": w, "height": h})
        for d in im.detections:
            if d.box is None:
                continue
            x1, y1, x2, y2 = d.box
            annotations.append({"id": len(annotations) + 1, "image_id": k, "category_id": ids[d.label],
                                "bbox": [x1, y1, x2 - x1, y2 - y1], "area": (x2 - x1) * (y2 - y1),
                                "iscrowd": 0, "score": d.score})
    return {"images": images, "annotations": annotations,
            "categories": [{"id": i, "name": n} for n, i in ids.items()]}


# --- YOLO txt -------------------------------------------------------------------------------------


def parse_yolo(text: str, classes: Sequence[str], catalog: Catalog) -> Labels:
    """Return the normalised detections of one YOLO label file, ``classes`` naming its class ids."""
    types = [_resolve(catalog, c, "YOLO class") for c in classes]
    dets: list[Detection] = []
    for n, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) not in (5, 6):
            raise DetectorError(f"line {n}: expected 'class cx cy w h [score]', got {len(fields)} fields")
        try:
            cls = int(fields[0])
            cx, cy, w, h = (_num(float(v), f"line {n}") for v in fields[1:5])
            score = _num(float(fields[5]), f"line {n}") if len(fields) == 6 else 1.0
        except ValueError:
            raise DetectorError(f"line {n}: not numbers: {line.strip()!r}") from None
        if not 0 <= cls < len(types):
            raise DetectorError(f"line {n}: class {cls} is not in the class list ({len(types)} classes)")
        dets.append(Detection(types[cls], min(1.0, max(0.0, score)),
                              (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)))
    return Labels(tuple(dets), normalized=True)


def parse_classes(data: Any) -> list[str]:
    """Return the class names of a class list: lines of text, or a YAML value with ``names``."""
    if isinstance(data, str):
        return [line.strip() for line in data.splitlines() if line.strip()]
    names = data.get("names") if isinstance(data, dict) else data
    if isinstance(names, dict):
        return [str(names[k]) for k in sorted(names)]
    if isinstance(names, list):
        return [str(v) for v in names]
    raise DetectorError("not a class list: expected one name per line, or 'names:' in YAML")


def dump_yolo(detections: Sequence[Detection], size: tuple[int, int], classes: Sequence[str]) -> str:
    """Return one image's detections as a YOLO label file (normalised, with the score)."""
    w, h = size
    lines = []
    for d in detections:
        if d.box is None:
            continue
        x1, y1, x2, y2 = d.box
        lines.append(f"{classes.index(d.label)} {(x1 + x2) / 2 / w:.6f} {(y1 + y2) / 2 / h:.6f} "
                     f"{(x2 - x1) / w:.6f} {(y2 - y1) / h:.6f} {d.score:.4f}")
    return "\n".join(lines) + ("\n" if lines else "")


# --- labelme --------------------------------------------------------------------------------------


def parse_labelme(data: Any, catalog: Catalog) -> tuple[str | None, Labels]:
    """Return the image stem a labelme file names (None if it names none) and its detections."""
    if not isinstance(data, dict) or not isinstance(data.get("shapes"), list):
        raise DetectorError("not a labelme file: no 'shapes' list")
    dets: list[Detection] = []
    for i, s in enumerate(data["shapes"]):
        where = f"shapes.{i}"
        if not isinstance(s, dict) or not isinstance(s.get("label"), str):
            raise DetectorError(f"{where}: needs a 'label'")
        pts = s.get("points")
        if not isinstance(pts, list) or len(pts) < 2:
            continue  # a point or an empty shape has no box
        xs = [_num(p[0], where) for p in pts if isinstance(p, list | tuple) and len(p) == 2]
        ys = [_num(p[1], where) for p in pts if isinstance(p, list | tuple) and len(p) == 2]
        if len(xs) < 2:
            raise DetectorError(f"{where}: points must be [x, y] pairs")
        score = min(1.0, max(0.0, _num(s.get("score", 1.0), where)))
        label = _resolve(catalog, s["label"], "labelme label")
        dets.append(Detection(label, score, (min(xs), min(ys), max(xs), max(ys))))
    path = data.get("imagePath")
    return (stem(path) if isinstance(path, str) and path else None), Labels(tuple(dets))


def dump_labelme(name: str, detections: Sequence[Detection], size: tuple[int, int]) -> dict[str, Any]:
    """Return one image's detections as a labelme file of rectangles."""
    shapes: list[dict[str, Any]] = [
        {"label": d.label, "points": [[d.box[0], d.box[1]], [d.box[2], d.box[3]]], "group_id": None,
         "shape_type": "rectangle", "flags": {}, "score": d.score}
        for d in detections if d.box is not None]
    return {"version": "5.4.1", "flags": {}, "shapes": shapes, "imagePath": f"{name}.png", "imageData": None,
            "imageWidth": size[0], "imageHeight": size[1]}
