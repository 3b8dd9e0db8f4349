"""The manual as pixels: pages as read, and the instruction images cut from them.

Pixel arrays are ``H x W x 3`` RGB ``uint8``. These values hold arrays, so they compare by identity
(``eq=False``); they are frozen all the same, and nothing here mutates an array it was given.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..model import ImageKind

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
    False takes the page whole; ``kind`` is None when nobody said whether it is a parts list."""

    number: int
    name: str
    pixels: Pixels
    source: str
    regions: tuple[RegionSpec, ...] | None = None
    kind: ImageKind | None = None
    split: bool = True


@dataclass(frozen=True, slots=True, eq=False)
class InstructionImage:
    """One instruction image: ``region`` of page ``page`` (1-based, named ``page_name``, ``page_size``
    pixels wide and high), its pixels, and its kind if known."""

    name: str
    page: int
    region: Region
    pixels: Pixels
    kind: ImageKind | None = None
    page_name: str = ""
    page_size: tuple[int, int] = (0, 0)

    @property
    def size(self) -> tuple[int, int]:
        """Width and height in pixels."""
        return int(self.pixels.shape[1]), int(self.pixels.shape[0])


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
