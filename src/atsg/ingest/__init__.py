"""Reading a manual as pixels and cutting it into instruction images.

    pdf.PdfPages            a PDF, each page rendered by PDFium at ``dpi``
    folder.FolderPages      a folder of PNG/JPEG page images, in natural order
    manifest.ManifestPages  a YAML manifest naming pages (of a PDF or image files) and their step regions
    split.cut_pages         pages -> instruction images, by the manifest's regions or the white gutters

:func:`open_manual` picks the reader from the path; every fault is a one-line
:class:`~atsg.errors.ManualError` naming the file.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sized
from dataclasses import replace
from pathlib import Path
from typing import Protocol

from ..errors import ManualError
from .folder import SUFFIXES, FolderPages, read_image
from .manifest import ManifestPages
from .model import PARTS, STEP, InstructionImage, Page, Pixels, Region, RegionSpec
from .pdf import PdfPages
from .split import SplitOptions, cut_pages, split_regions

__all__ = [
    "PARTS",
    "STEP",
    "FolderPages",
    "InstructionImage",
    "ManifestPages",
    "Page",
    "Pages",
    "PdfPages",
    "Pixels",
    "Region",
    "RegionSpec",
    "SplitOptions",
    "cut_pages",
    "instruction_images",
    "open_manual",
    "split_regions",
    "unique_names",
]


class Pages(Sized, Protocol):
    """A manual's pages: how many, and the pages themselves, read one at a time."""

    def __iter__(self) -> Iterator[Page]: ...


class _OneImage:
    def __init__(self, path: Path, dpi: float) -> None:
        self.path = path
        self.dpi = dpi
        read_image(path)  # fail now, not half-way through a run

    def __len__(self) -> int:
        return 1

    def __iter__(self) -> Iterator[Page]:
        yield Page(1, self.path.stem, read_image(self.path), str(self.path), dpi=self.dpi)


def open_manual(path: str | Path, dpi: float = 150.0) -> Pages:
    """Return the pages of the manual at ``path``: a PDF, a folder of images, a manifest (.yaml/.yml),
    or a single page image; ``dpi`` is the resolution PDF pages are rendered at, and that of page images
    whose file does not state its own. Opening checks what can be checked cheaply (the PDF opens, the folder has
    images); a page that fails later fails when it is read."""
    p = Path(path)
    if p.is_dir():
        return FolderPages(p, dpi)
    if not p.exists():
        raise ManualError("no such file or folder", p)
    suffix = p.suffix.lower()
    if suffix == ".pdf":
        return PdfPages(p, dpi)
    if suffix in (".yaml", ".yml"):
        return ManifestPages(p, dpi)
    if suffix in SUFFIXES:
        return _OneImage(p, dpi)
    raise ManualError("not a manual: give a PDF, a folder of PNG/JPEG pages, a page image or a YAML manifest", p)


def unique_names(images: list[InstructionImage]) -> list[InstructionImage]:
    """Return ``images`` with repeated names made unique (``name``, ``name~2``, ...), so that each image
    has its own file and its own entry in the detections."""
    seen: dict[str, int] = {}
    out: list[InstructionImage] = []
    for im in images:
        name = as_text(im.name)
        n = seen.get(name, 0) + 1
        seen[name] = n
        if n == 1 and name == im.name:
            out.append(im)
        else:
            out.append(replace(im, name=name if n == 1 else f"{name}~{n}"))
    return out


def as_text(name: str) -> str:
    """Return ``name`` as text that every writer can encode: a file name that is not UTF-8 comes from the
    file system with lone surrogates in it (Python's surrogateescape); each becomes U+FFFD."""
    if name.isascii():
        return name
    return "".join("\ufffd" if "\ud800" <= ch <= "\udfff" else ch for ch in name)


def instruction_images(path: str | Path, dpi: float = 150.0, gutter: float = 0.3,
                       page_done: Callable[[], None] | None = None) -> list[InstructionImage]:
    """Return every instruction image of the manual at ``path`` (pages rendered at ``dpi``, split at
    white gutters of ``gutter`` inches), uniquely named; ``page_done()`` is called after each page."""
    pages = open_manual(path, dpi)
    options = SplitOptions.for_dpi(dpi, gutter)

    def counted() -> Iterator[Page]:
        for page in pages:
            yield page
            if page_done is not None:
                page_done()

    images = unique_names(list(cut_pages(counted(), options)))
    if not images:
        raise ManualError("the manual has no pages", path)
    return images
