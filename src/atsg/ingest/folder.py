"""Folders of page images (PNG, JPEG) in natural order: ``page-2.png`` before ``page-10.png``."""

from __future__ import annotations

import io
import re
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from .. import limits
from ..errors import AtsgError, ManualError
from ..io import inputs
from .model import Page, Pixels, as_rgb

SUFFIXES = (".png", ".jpg", ".jpeg")
_DIGITS = re.compile(r"(\d+)")


def natural_key(name: str) -> tuple[tuple[int, int | str], ...]:
    """Return a sort key that orders the digit runs of ``name`` as numbers (``a2`` before ``a10``)."""
    return tuple((0, int(part)) if part.isdigit() else (1, part.lower()) for part in _DIGITS.split(name) if part)


def read_image(path: Path, root: Path | None = None) -> Pixels:
    """Return the RGB pixels of an image file (inside ``root`` if given, see :mod:`atsg.io.inputs`);
    raise :class:`ManualError` naming it if unreadable, or :class:`~atsg.limits.LimitError` past
    ``limits.PAGE_PIXELS`` (checked from its header, before its pixels are decoded)."""
    try:
        data = inputs.read_bytes(path, limits.IMAGE_BYTES, root, "image")
    except limits.LimitError:
        raise
    except AtsgError as exc:
        raise ManualError(exc.message, exc.path) from None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(data)) as opened:
                w, h = opened.size
                limits.check(w * h, limits.PAGE_PIXELS, f"pixels of a {w} x {h} image")
                opened.load()
                im: Image.Image = opened
                if im.mode not in ("RGB", "RGBA", "L"):
                    im = im.convert("RGBA" if "A" in im.getbands() else "RGB")
                return as_rgb(np.asarray(im, dtype=np.uint8))
    except AtsgError as exc:
        raise exc.with_path(path) from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise limits.LimitError(f"over atsg's limit of {limits.PAGE_PIXELS:,} pixels for an image", path) from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        reason = "not a readable PNG or JPEG image" if isinstance(exc, UnidentifiedImageError) else str(exc)
        raise ManualError(reason, path) from None


def image_dpi(path: Path) -> float | None:
    """Return the resolution an image file states (a PNG's pHYs, a JPEG's JFIF density), to the nearest
    whole dpi; None when it states none."""
    try:
        with Image.open(path) as opened:
            dpi = opened.info.get("dpi")
    except (UnidentifiedImageError, OSError, ValueError):
        return None
    if not isinstance(dpi, tuple) or not dpi or not float(dpi[0]) > 1.0:
        return None
    return float(round(float(dpi[0])))


class FolderPages:
    """The image files of one folder, read lazily, in natural order of their names; a page is at the dpi
    its file states, else at ``dpi``."""

    def __init__(self, path: str | Path, dpi: float = 150.0) -> None:
        self.path = Path(path)
        self.dpi = dpi
        if not self.path.is_dir():
            raise ManualError("no such folder", self.path)
        files = [p for p in self.path.iterdir() if p.suffix.lower() in SUFFIXES and not p.is_dir()]
        if not files:
            raise ManualError("the folder holds no PNG or JPEG page image", self.path)
        self.files = tuple(sorted(files, key=lambda p: natural_key(p.name)))

    def __len__(self) -> int:
        return len(self.files)

    def __iter__(self) -> Iterator[Page]:
        for i, f in enumerate(self.files):
            yield Page(i + 1, f.stem, read_image(f, self.path), str(f), dpi=image_dpi(f) or self.dpi)  # no link out
