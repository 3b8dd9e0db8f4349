"""A manual's pages kept PNG-compressed in memory (:mod:`.codec`), decoded one at a time where they are
used: a reader that must come back to its pages (the inventory's templates, the step images, the drawings
of what was read) holds a 300-page manual in tens of megabytes rather than two gigabytes.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import overload

import numpy as np
import numpy.typing as npt

from .codec import pack, unpack
from .model import Pixels, grey

__all__ = ["Greys", "PackedPages", "pack", "unpack"]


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
