"""The ``labels`` detector: detections someone already has, read from a file or a folder.

    FILE.json        our detections format, COCO, or one labelme file (told apart by their keys)
    FOLDER/          YOLO txt files (class list: --classes, or classes.txt / data.yaml in the folder),
                     or labelme JSON files

Labels are matched to instruction images by name (file stem). Labels of a whole page (named like the
page) are shared out to the page's instruction images: each box goes to the image holding its centre,
in that image's coordinates (our own detections.json from an earlier run is placed on its pages by
the images.json beside it). Labels that name no image at all, but as many images as the manual has,
are matched in order (with a warning).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..catalog import Catalog
from ..errors import AtsgError, DetectorError
from ..ingest.model import InstructionImage
from ..io.detections import parse_detections
from ..io.files import read_json, read_text, read_yaml
from ..model import Detection
from .base import DetectorBase, DetectorInput
from .labelfmt import Labels, LabelSet, parse_classes, parse_coco, parse_labelme, parse_yolo, stem
from .nms import reading_order

_CLASS_FILES = ("classes.txt", "obj.names", "data.yaml", "dataset.yaml")


def _named(path: Path, fn: Any, *args: Any) -> Any:
    try:
        return fn(*args)
    except AtsgError as exc:
        raise exc.with_path(path) from None


def _classes(folder: Path, given: Path | None) -> list[str]:
    candidates = [given] if given is not None else [folder / n for n in _CLASS_FILES] + \
        [folder.parent / n for n in _CLASS_FILES]
    for c in candidates:
        if c is not None and c.is_file():
            data = read_yaml(c) if c.suffix in (".yaml", ".yml") else read_text(c)
            names: list[str] = _named(c, parse_classes, data)
            if not names:
                raise DetectorError("the class list is empty", c)
            return names
    if given is not None:
        raise DetectorError("no such file", given)
    raise DetectorError("YOLO labels need a class list: put classes.txt in the folder or give --classes", folder)


def _run_offsets(path: Path) -> dict[str, tuple[float, float]]:
    """Return where each image of an earlier ``atsg run`` lay on its page, from the ``images.json``
    beside its ``detections.json`` (nothing when there is none)."""
    beside = path.parent / "images.json"
    if path.name != "detections.json" or not beside.is_file():
        return {}
    try:
        rows = read_json(beside)["images"]
        return {str(r["image"]): (float(r["region"][0]), float(r["region"][1])) for r in rows}
    except (AtsgError, KeyError, TypeError, ValueError, IndexError):
        return {}


def read_labels(path: Path, catalog: Catalog, classes: Path | None = None) -> LabelSet:
    """Return the detections at ``path`` per image name; raise a one-line error naming the file at fault."""
    if path.is_dir():
        txts = sorted(p for p in path.glob("*.txt") if p.name not in _CLASS_FILES)
        jsons = sorted(path.glob("*.json"))
        if txts:
            names = _classes(path, classes)
            return {p.stem: _named(p, parse_yolo, read_text(p), names, catalog) for p in txts}
        if jsons:
            out: LabelSet = {}
            for p in jsons:
                image, labels = _named(p, parse_labelme, read_json(p), catalog)
                out[image or p.stem] = labels
            return out
        raise DetectorError("the folder holds no YOLO .txt or labelme .json label files", path)
    if not path.exists():
        raise DetectorError("no such file or folder", path)
    data = read_json(path)
    if (isinstance(data, dict) and "annotations" in data) or isinstance(data, list):
        result: LabelSet = _named(path, parse_coco, data, catalog)
        return result
    if isinstance(data, dict) and "shapes" in data:
        image, labels = _named(path, parse_labelme, data, catalog)
        return {image or path.stem: labels}
    if isinstance(data, dict) and "images" in data:
        manual = _named(path, parse_detections, data, catalog)
        offsets = _run_offsets(path)
        return {im.name: Labels(im.detections, offset=offsets.get(im.name, (0.0, 0.0))) for im in manual.images}
    raise DetectorError("not a label file: expected our detections JSON, COCO JSON or labelme JSON", path)


def _scaled(d: Detection, w: float, h: float) -> Detection:
    if d.box is None:
        return d
    x1, y1, x2, y2 = d.box
    return Detection(d.label, d.score, (x1 * w, y1 * h, x2 * w, y2 * h))


class LabelsDetector(DetectorBase):
    """Looks each instruction image up by name, else its page by name (sharing the page's boxes out)."""

    def __init__(self, labels: LabelSet, source: str) -> None:
        self.labels = labels
        self.source = source
        self.by_order: dict[str, str] = {}  # image name -> label key, when names fit nothing

    def find(self, image: InstructionImage) -> tuple[Detection, ...] | None:
        """Return the image's detections, in its pixels; None when the labels name neither it nor its page."""
        key = self.by_order.get(image.name)
        own = self.labels.get(key) if key is not None else (self.labels.get(image.name) or
                                                              self.labels.get(stem(image.name)))
        if own is not None:
            w, h = image.size
            return tuple(_scaled(d, w, h) for d in own.detections) if own.normalized else own.detections
        page = self.labels.get(image.page_name) if image.page_name else None
        if page is None:
            return None
        x0, y0, x1, y1 = image.region
        pw, ph = image.page_size
        out: list[Detection] = []
        ox, oy = page.offset
        for d in page.detections:
            if page.normalized:
                d = _scaled(d, pw, ph)
            if d.box is None:
                continue
            bx1, by1, bx2, by2 = d.box[0] + ox, d.box[1] + oy, d.box[2] + ox, d.box[3] + oy
            cx, cy = (bx1 + bx2) / 2, (by1 + by2) / 2
            if x0 <= cx < x1 and y0 <= cy < y1:
                b = (max(0.0, bx1 - x0), max(0.0, by1 - y0),
                     min(float(x1 - x0), bx2 - x0), min(float(y1 - y0), by2 - y0))
                out.append(Detection(d.label, d.score, b))
        return tuple(out)

    def __call__(self, image: InstructionImage) -> tuple[Detection, ...]:
        found = self.find(image)
        return () if found is None else reading_order(found)

    def check(self, images: list[InstructionImage]) -> list[str]:
        """Return warnings about labels that fit no image; raise when they fit none at all."""
        names = {im.name for im in images} | {stem(im.name) for im in images} | {im.page_name for im in images}
        unused = sorted(k for k in self.labels if k not in names)
        if self.labels and len(unused) == len(self.labels) and len(self.labels) == len(images):
            # Other names, same number of images (labels written for another split): take them in order.
            self.by_order = dict(zip((im.name for im in images), self.labels, strict=True))
            return [f"{self.source}: no label names an image of this manual; matched its {len(images)} "
                    "label images to the instruction images in order"]
        if self.labels and len(unused) == len(self.labels):
            known = ", ".join(im.name for im in images[:3]) + (", ..." if len(images) > 3 else "")
            raise DetectorError(f"no label names an image of this manual (its images are {known}; "
                                f"the labels name {', '.join(unused[:3])}{', ...' if len(unused) > 3 else ''})",
                                self.source)
        missing = [im.name for im in images if self.find(im) is None]
        out = []
        if unused:
            out.append(f"{self.source}: labels of {len(unused)} image(s) fit no instruction image: "
                       f"{', '.join(unused[:5])}")
        if missing:
            out.append(f"{self.source}: no labels for {len(missing)} image(s): {', '.join(missing[:5])}")
        return out


def create(config: DetectorInput) -> LabelsDetector:
    """Read the labels of ``config``; raise a one-line error when they cannot be used."""
    if config.labels is None:
        raise DetectorError("the labels detector needs --labels FILE_OR_FOLDER")
    return LabelsDetector(read_labels(config.labels, config.catalog, config.classes), str(config.labels))
