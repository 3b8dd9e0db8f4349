"""A manifest (YAML) naming a manual's pages and, where a page holds several steps, their regions::

    source: manual.pdf            # optional: the PDF that ``page:`` entries number (relative to this file)
    dpi: 150                      # optional: the resolution PDF pages are rendered at (regions use it)
    pages:
      - {page: 1, kind: parts}    # a page of ``source``, 1-based; ``kind: parts`` marks a parts list
      - page: 2
        regions:                  # the step regions in page pixels, [x1, y1, x2, y2]
          - [40, 60, 800, 700]
          - {box: [40, 720, 800, 1400], kind: step, name: step-2}
      - {file: scans/p3.png, split: false}   # an image file; ``split: false`` takes the page whole

Pages without ``regions`` (and not ``split: false``) are split by their white gutters.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..errors import AtsgError, ManualError
from ..io.files import read_yaml
from ..model import ImageKind
from ..validation import describe
from .folder import read_image
from .model import Page, Region, RegionSpec
from .pdf import PdfPages

_Box = Annotated[list[int], Field(min_length=4, max_length=4)]


class _Region(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    box: _Box
    kind: Literal["step", "parts"] | None = None
    name: str | None = Field(default=None, min_length=1)


class _Page(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    page: int | None = Field(default=None, ge=1)
    file: str | None = Field(default=None, min_length=1)
    kind: Literal["step", "parts"] | None = None
    split: bool = True
    regions: list[_Box | _Region] | None = None

    @model_validator(mode="after")
    def _one_source(self) -> _Page:
        if (self.page is None) == (self.file is None):
            raise ValueError("each page needs exactly one of 'page' (a page of 'source') or 'file'")
        return self


class _Manifest(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    source: str | None = None
    dpi: float | None = Field(default=None, gt=0, le=1200)
    pages: list[_Page] = Field(min_length=1)


def _kind(kind: str | None) -> ImageKind | None:
    return None if kind is None else ImageKind(kind)


def _check_box(values: list[int], where: str) -> Region:
    x1, y1, x2, y2 = values
    box = (x1, y1, x2, y2)
    if x2 <= x1 or y2 <= y1 or x1 < 0 or y1 < 0:
        raise ManualError(f"{where}: a region must be [x1, y1, x2, y2] with 0 <= x1 < x2 and 0 <= y1 < y2")
    return box


class ManifestPages:
    """The pages a manifest names, in its order, each with the regions and kind it gives."""

    def __init__(self, path: str | Path, dpi: float = 150.0) -> None:
        self.path = Path(path)
        data = read_yaml(self.path)
        try:
            raw = _Manifest.model_validate(data)
        except ValidationError as exc:
            raise ManualError(describe(exc), self.path) from None
        self.raw = raw
        self.dpi = raw.dpi or dpi
        self.pdf: PdfPages | None = None
        if raw.source is not None:
            self.pdf = PdfPages(self.path.parent / raw.source, self.dpi)
        for i, p in enumerate(raw.pages):
            if p.page is not None:
                if self.pdf is None:
                    raise ManualError(f"pages.{i}: 'page' needs a 'source' PDF at the top of the manifest",
                                      self.path)
                if p.page > len(self.pdf):
                    raise ManualError(f"pages.{i}: page {p.page} is not in {raw.source} "
                                      f"(it has {len(self.pdf)})", self.path)
        self.specs = tuple(self._regions(i, p) for i, p in enumerate(raw.pages))

    def _regions(self, i: int, p: _Page) -> tuple[RegionSpec, ...] | None:
        if p.regions is None:
            return None
        if not p.regions:
            raise ManualError(f"pages.{i}.regions: empty; leave it out to split the page automatically", self.path)
        specs: list[RegionSpec] = []
        for k, r in enumerate(p.regions):
            try:
                if isinstance(r, _Region):
                    specs.append(RegionSpec(_check_box(r.box, f"pages.{i}.regions.{k}"), _kind(r.kind), r.name))
                else:
                    specs.append(RegionSpec(_check_box(r, f"pages.{i}.regions.{k}")))
            except AtsgError as exc:
                raise exc.with_path(self.path) from None
        return tuple(specs)

    def __len__(self) -> int:
        return len(self.raw.pages)

    def __iter__(self) -> Iterator[Page]:
        for i, (p, regions) in enumerate(zip(self.raw.pages, self.specs, strict=True)):
            if p.page is not None:
                assert self.pdf is not None
                src = self.pdf.page(p.page)
                pixels, name, source = src.pixels, src.name, src.source
            else:
                assert p.file is not None
                f = self.path.parent / p.file
                pixels, name, source = read_image(f), Path(p.file).stem, str(f)
            h, w = pixels.shape[:2]
            for k, spec in enumerate(regions or ()):
                if spec.box[2] > w or spec.box[3] > h:
                    raise ManualError(f"pages.{i}.regions.{k}: {list(spec.box)} lies outside the page "
                                      f"({w} x {h} pixels)", self.path)
            yield Page(p.page or i + 1, name, pixels, source, regions, _kind(p.kind), p.split)
