"""The ground truth of a generated manual (``truth.json``, schema ``atsg-truth/1``)::

    {"schema": "atsg-truth/1", "dpi": 150,
     "images": [{"image": "image-1", "page": 1, "region": [x1, y1, x2, y2], "kind": "parts" | "step",
                 "objects": [{"label", "box" (relative to the region), "visible", "inset"}]}],
     "units": [[step, motion, main, part], ...]}      step: 1-based among the "step" images

A visible object is drawn in its image (an ``inset`` one in a detail box that repeats a part); an
invisible one is there but hidden (a screw inside its hole), so no detector is asked to find it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import FileFormatError
from ..io.files import read_json
from ..validation import describe

SCHEMA = "atsg-truth/1"


@dataclass(frozen=True, slots=True)
class TruthObject:
    label: str
    box: tuple[float, float, float, float]
    visible: bool = True
    inset: bool = False


@dataclass(frozen=True, slots=True)
class TruthImage:
    image: str
    page: int
    region: tuple[int, int, int, int]
    kind: str
    objects: tuple[TruthObject, ...]


@dataclass(frozen=True, slots=True)
class Truth:
    dpi: float
    images: tuple[TruthImage, ...]
    units: tuple[tuple[int, str, str, str], ...]
    product: str = ""  # the product it is the truth of ("" in a file that does not say)

    @property
    def steps(self) -> tuple[TruthImage, ...]:
        return tuple(im for im in self.images if im.kind == "step")


class _Obj(BaseModel):
    model_config = ConfigDict(extra="ignore", strict=True)
    label: str = Field(min_length=1)
    box: tuple[float, float, float, float]
    visible: bool = True
    inset: bool = False


class _Image(BaseModel):
    model_config = ConfigDict(extra="ignore", strict=True)
    image: str | None = None
    page: int = Field(ge=1)
    region: tuple[int, int, int, int]
    kind: Literal["step", "parts"] = "step"
    objects: list[_Obj] = []


class _Truth(BaseModel):
    model_config = ConfigDict(extra="ignore", strict=True)
    schema_: Literal["atsg-truth/1"] = Field(alias="schema")
    product: str = ""
    dpi: float = 150.0
    images: list[_Image]
    units: list[tuple[int, str, str, str]] = []


def parse_truth(data: object) -> Truth:
    """Validate a loaded ``truth.json`` and return the :class:`Truth`."""
    try:
        raw = _Truth.model_validate(data, strict=False)
    except ValidationError as exc:
        raise FileFormatError(f"not an {SCHEMA} file: {describe(exc)}") from None
    images = tuple(TruthImage(im.image or f"image-{i + 1}", im.page, im.region, im.kind,
                              tuple(TruthObject(o.label, o.box, o.visible, o.inset) for o in im.objects))
                   for i, im in enumerate(raw.images))
    return Truth(raw.dpi, images, tuple(raw.units), raw.product)


def read_truth(path: str | Path) -> Truth:
    """Read ``truth.json``; every fault is raised naming ``path``."""
    data = read_json(path)
    try:
        return parse_truth(data)
    except FileFormatError as exc:
        raise exc.with_path(path) from None
