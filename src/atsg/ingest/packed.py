"""A manual's pages kept PNG-compressed in memory, decoded one at a time where they are used.

A page at 150 dpi is 6.5 MB of RGB pixels; the same line art compressed is a few hundred kilobytes, so
a reader that must come back to its pages (the inventory's templates, the step images, the drawings of
what was read) holds a 300-page manual in tens of megabytes rather than two gigabytes, at the price of a
few milliseconds per decoding.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import overload

import cv2
import numpy as np
import numpy.typing as npt

from .model import Pixels, grey

_LEVEL = 1  # PNG compression: the fastest level already shrinks line art thirtyfold


def pack(pixels: Pixels) -> bytes:
    """Return ``pixels`` (RGB) as PNG bytes."""
    ok, data = cv2.imencode(".png", np.ascontiguousarray(pixels[:, :, ::-1]), [cv2.IMWRITE_PNG_COMPRESSION, _LEVEL])
    assert ok
    return bytes(data)


def unpack(data: bytes) -> Pixels:
    """Return the RGB pixels of :func:`pack`'s bytes."""
    bgr = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    assert bgr is not None
    return np.ascontiguousarray(np.asarray(bgr, np.uint8)[:, :, ::-1])


class PackedPages(Sequence[Pixels]):
    """Pages (RGB) kept compressed; indexing decodes one. :attr:`greys` is the same pages as grey."""

    def __init__(self, pages: Sequence[bytes] = ()) -> None:
        self._pages = list(pages)

    def append(self, pixels: Pixels) -> None:
        self._pages.append(pack(pixels))

    def __setitem__(self, index: int, pixels: Pixels) -> None:
        self._pages[index] = pack(pixels)

    def __len__(self) -> int:
        return len(self._pages)

    @overload
    def __getitem__(self, index: int) -> Pixels: ...

    @overload
    def __getitem__(self, index: slice) -> PackedPages: ...

    def __getitem__(self, index: int | slice) -> Pixels | PackedPages:
        if isinstance(index, slice):
            return PackedPages(self._pages[index])
        return unpack(self._pages[index])

    def __iter__(self) -> Iterator[Pixels]:
        for data in self._pages:
            yield unpack(data)

    @property
    def greys(self) -> Greys:
        return Greys(self)

    @property
    def nbytes(self) -> int:
        """Return the compressed size of all pages."""
        return sum(len(p) for p in self._pages)


class Greys(Sequence[npt.NDArray[np.uint8]]):
    """The grey view of :class:`PackedPages` (each page decoded when it is used)."""

    def __init__(self, pages: PackedPages) -> None:
        self._pages = pages

    def __len__(self) -> int:
        return len(self._pages)

    @overload
    def __getitem__(self, index: int) -> npt.NDArray[np.uint8]: ...

    @overload
    def __getitem__(self, index: slice) -> Greys: ...

    def __getitem__(self, index: int | slice) -> npt.NDArray[np.uint8] | Greys:
        if isinstance(index, slice):
            return Greys(self._pages[index])
        return grey(self._pages[index])

    def __iter__(self) -> Iterator[npt.NDArray[np.uint8]]:
        for p in self._pages:
            yield grey(p)
