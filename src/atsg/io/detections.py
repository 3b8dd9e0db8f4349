"""The detections file: the ordered images of a manual and what was detected in each.

    {"source": "...",                                  optional
     "images": [
       {"image": "page-3-step-1",                      optional name
        "kind": "step",                                "step" (default) or "parts" (skipped)
        "detections": ["seat", {"label": "screw", "score": 0.91, "box": [x1, y1, x2, y2]}]}]}

A bare string is a detection with score 1.0 and no box. Labels are catalog types or aliases.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..catalog import Catalog
from ..errors import AtsgError, FileFormatError
from ..gcpause import collector_paused
from ..model import Detection, Image, ImageKind, Manual, new_detection
from ..validation import describe
from .files import read_json


class _Det(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    label: str = Field(min_length=1)
    score: Annotated[float, Field(ge=0.0, le=1.0)] = 1.0
    box: Annotated[list[float], Field(min_length=4, max_length=4)] | None = None

    @model_validator(mode="after")
    def _box_order(self) -> _Det:
        if self.box is not None and (self.box[2] < self.box[0] or self.box[3] < self.box[1]):
            raise ValueError("box must be [x1, y1, x2, y2] with x1 <= x2 and y1 <= y2")
        return self


class _Image(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    image: str | None = None
    kind: Literal["step", "parts"] = "step"
    detections: list[_Det] = []

    @field_validator("detections", mode="before")
    @classmethod
    def _bare_labels(cls, value: object) -> object:
        # A bare string is a detection of that label; turning it into a mapping first keeps the
        # error messages about one shape instead of a union of two.
        if isinstance(value, list):
            return [{"label": d} if isinstance(d, str) else d for d in value]
        return value


class _File(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    source: str = ""
    images: list[_Image]


# What the one-pass reader checks, taken from the models so that the two cannot drift apart.
_FILE_KEYS = frozenset(_File.model_fields)
_IMAGE_KEYS = frozenset(_Image.model_fields)
_DET_KEYS = frozenset(_Det.model_fields)
_KINDS = {k: ImageKind(k) for k in get_args(_Image.model_fields["kind"].annotation)}


class _AsWritten(dict[str, str]):
    """Labels taken as the types they name, for a file read without a catalog (a run's own detections)."""

    def get(self, label: str, default: Any = None) -> Any:
        return label or default


def _types(catalog: Catalog | None) -> Mapping[str, str]:
    return catalog.label_types if catalog is not None else _AsWritten()


def _number(x: object) -> bool:
    t = type(x)
    return t is float or t is int  # exactly: a bool is an int to Python but not a number to the format


def _well_formed(data: object, catalog: Catalog | None) -> Manual | None:
    """Return the :class:`Manual` of a document that is plainly well formed, in one pass; ``None`` for
    anything else, which the models of :func:`parse_detections` then judge and word.

    Validating 100,000 detections through the pydantic models (a model object and an after-validator
    call each) was most of reading a large file. This pass accepts only what the models surely accept
    (exact JSON types, no extra keys, the same bounds, known labels) and makes the same values; a
    property test holds it to that. On the first doubt it gives up rather than deciding, so every
    error is still found, ordered and worded by the models.
    """
    if type(data) is not dict or not data.keys() <= _FILE_KEYS:
        return None
    source, raw_images = data.get("source", ""), data.get("images")
    if type(source) is not str or type(raw_images) is not list:
        return None
    labels = _types(catalog)
    images: list[Image] = []
    for i, im in enumerate(raw_images):
        if type(im) is not dict or not im.keys() <= _IMAGE_KEYS:
            return None
        name, kind, raw = im.get("image"), im.get("kind", "step"), im.get("detections", [])
        if (name is not None and type(name) is not str) or type(kind) is not str or kind not in _KINDS \
                or type(raw) is not list:
            return None
        dets: list[Detection] = []
        for d in raw:
            label: object
            if type(d) is str:
                label, score, box = d, 1.0, None
            elif type(d) is dict and d.keys() <= _DET_KEYS:
                label, score, b = d.get("label"), d.get("score", 1.0), d.get("box")
                if not _number(score) or not 0.0 <= score <= 1.0:
                    return None
                score = float(score)
                if b is None:
                    box = None
                elif (type(b) is list and len(b) == 4 and _number(b[0]) and _number(b[1]) and _number(b[2])
                      and _number(b[3]) and b[0] <= b[2] and b[1] <= b[3]):
                    box = (float(b[0]), float(b[1]), float(b[2]), float(b[3]))
                else:
                    return None
            else:
                return None
            type_ = labels.get(label) if type(label) is str else None
            if type_ is None:  # unknown or empty: the models and the catalog say which, and where
                return None
            dets.append(new_detection(type_, score, box))
        images.append(Image(name or f"image-{i + 1}", tuple(dets), _KINDS[kind]))
    return Manual(tuple(images), source)


def parse_detections(data: object, catalog: Catalog | None) -> Manual:
    """Validate loaded JSON against the format and the catalog's labels; return the :class:`Manual`.

    Without a catalog, each label is taken as the type it names (a run folder's own detections)."""
    manual = _well_formed(data, catalog)
    return manual if manual is not None else _by_models(data, catalog)


def _by_models(data: object, catalog: Catalog | None) -> Manual:
    """Return the :class:`Manual` of ``data`` as the pydantic models judge it: every fault raised, with
    where it is."""
    try:
        raw = _File.model_validate(data)
    except ValidationError as exc:
        raise FileFormatError(describe(exc)) from None
    images: list[Image] = []
    known: dict[str, str] = {}  # label -> type, resolved once per label (100,000 detections, a few labels)
    for i, im in enumerate(raw.images):
        dets: list[Detection] = []
        for k, d in enumerate(im.detections):
            name = known.get(d.label)
            if name is None:
                try:
                    name = known[d.label] = d.label if catalog is None else catalog.resolve(d.label)
                except AtsgError as exc:
                    raise type(exc)(f"images.{i}.detections.{k}: {exc.message}") from None
            box = None if d.box is None else (d.box[0], d.box[1], d.box[2], d.box[3])
            dets.append(new_detection(name, d.score, box))
        images.append(Image(im.image or f"image-{i + 1}", tuple(dets), ImageKind(im.kind)))
    return Manual(tuple(images), raw.source)


def read_detections(path: str | Path, catalog: Catalog | None) -> Manual:
    """Read a detections file (labels resolved by ``catalog``; see :func:`parse_detections` for ``None``);
    every fault is raised naming ``path``."""
    try:
        with collector_paused():  # a value per detection, a few hundred thousand in all: see there
            manual = parse_detections(read_json(path), catalog)
    except AtsgError as exc:
        raise exc.with_path(path) from None
    return Manual(manual.images, manual.source or str(path))


def dump_detections(manual: Manual) -> dict[str, Any]:
    """Return the JSON value of ``manual`` in the detections format (labels as catalog types)."""
    def det(d: Detection) -> Any:
        if d.score == 1.0 and d.box is None:
            return d.label
        out: dict[str, Any] = {"label": d.label, "score": d.score}
        if d.box is not None:
            out["box"] = list(d.box)
        return out

    return {
        "source": manual.source,
        "images": [{"image": im.name, "kind": im.kind.value, "detections": [det(d) for d in im.detections]}
                   for im in manual.images],
    }
