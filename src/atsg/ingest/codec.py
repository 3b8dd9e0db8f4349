"""Pixels as PNG bytes in memory: what lets a manual's pages and instruction images stay compressed.

A 150 dpi page is 6.5 MB of RGB pixels; the same line art as PNG is a few hundred kilobytes, so a 300-page
manual is held in tens of megabytes rather than two gigabytes, at a few milliseconds per decoding.
"""

from __future__ import annotations

import struct

import cv2
import numpy as np
import numpy.typing as npt

Pixels = npt.NDArray[np.uint8]  # H x W x 3 RGB, as atsg.ingest.model names it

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


def png_size(data: bytes) -> tuple[int, int]:
    """Return the width and height that PNG bytes state in their header (no decoding)."""
    w, h = struct.unpack(">II", data[16:24])
    return int(w), int(h)
