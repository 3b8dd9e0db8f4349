"""The manual as pixels: pages as read, and the instruction images cut from them.

Pixel arrays are ``H x W x 3`` RGB ``uint8``. These values hold pixels, so they compare by identity
(``eq=False``); they are frozen all the same, and nothing here mutates an array it was given. A page is
held as pixels while it is cut; an instruction image, held for the whole run, as PNG bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..model import ImageKind
from .codec import pack, png_size, unpack

Pixels = npt.NDArray[np.uint8]
Region = tuple[int, int, int, int]  # x1, y1, x2, y2 in page pixels, x2/y2 exclusive

STEP = ImageKind.STEP
PARTS = ImageKind.PARTS


@dataclass(frozen=True, slots=True)
class RegionSpec:
    """A region a manifest names on its page: the box, and optionally its kind and its name."""

    box: Region
    kind: ImageKind | None = None
    name: str | None = None


@dataclass(frozen=True, slots=True, eq=False)
class Page:
    """One page of the manual. ``regions`` is None unless a manifest says where its steps are; ``split``
    False takes the page whole; ``kind`` is None when nobody said whether it is a parts list; ``dpi``: the
    resolution it was rendered (or scanned) at."""

    number: int
    name: str
    pixels: Pixels
    source: str
    regions: tuple[RegionSpec, ...] | None = None
    kind: ImageKind | None = None
    split: bool = True
    dpi: float = 150.0


@dataclass(frozen=True, slots=True, eq=False)
class InstructionImage:
    """One instruction image: ``region`` of page ``page`` (1-based, named ``page_name``, ``page_size``
    pixels wide and high), its pixels PNG-compressed (``data``; :attr:`pixels` decodes them), its kind if
    known, and the page's ``dpi`` (detectors size what they look for on the page by it).

    The pixels are kept compressed because a run holds every image of the manual from the cut to the
    writing of its files: a 300-page manual's images are then tens of megabytes, not two gigabytes. Make
    one from pixels with :meth:`of`."""

    name: str
    page: int
    region: Region
    data: bytes
    kind: ImageKind | None = None
    page_name: str = ""
    page_size: tuple[int, int] = (0, 0)
    dpi: float = 150.0

    @classmethod
    def of(cls, name: str, page: int, region: Region, pixels: Pixels, kind: ImageKind | None = None,
           page_name: str = "", page_size: tuple[int, int] = (0, 0), dpi: float = 150.0) -> InstructionImage:
        """Return the image of ``pixels`` (RGB), compressed."""
        return cls(name, page, region, pack(pixels), kind, page_name, page_size, dpi)

    @property
    def pixels(self) -> Pixels:
        """The RGB pixels, decoded anew on each use (keep the array while working on it)."""
        return unpack(self.data)

    @property
    def size(self) -> tuple[int, int]:
        """Width and height in pixels (from the PNG header: no decoding)."""
        return png_size(self.data)


def as_rgb(pixels: npt.NDArray[np.uint8]) -> Pixels:
    """Return ``pixels`` (grey, RGB or RGBA) as a contiguous RGB array; alpha is composited on white."""
    if pixels.ndim == 2:
        return np.ascontiguousarray(np.repeat(pixels[:, :, None], 3, axis=2))
    if pixels.shape[2] == 4:
        alpha = pixels[:, :, 3:4].astype(np.float32) / 255.0
        rgb = pixels[:, :, :3].astype(np.float32) * alpha + 255.0 * (1.0 - alpha)
        return np.ascontiguousarray(rgb.round().astype(np.uint8))
    return np.ascontiguousarray(pixels[:, :, :3])


def grey(pixels: Pixels) -> npt.NDArray[np.uint8]:
    """Return the luminance of an RGB array (ITU-R 601 weights, as OpenCV and Pillow use)."""
    if pixels.ndim == 2:
        return pixels
    weights = np.array([0.299, 0.587, 0.114], dtype=np.float32)
    return np.asarray((pixels[:, :, :3].astype(np.float32) @ weights).round().clip(0, 255), dtype=np.uint8)
