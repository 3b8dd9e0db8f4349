"""PDF manuals: every page rendered to pixels by PDFium (``pypdfium2``) at a chosen resolution."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pypdfium2 as pdfium

from .. import limits
from ..errors import AtsgError, ManualError
from ..io import inputs
from .model import Page, Pixels, as_rgb

_PASSWORD = 4  # PDFium's FPDF_ERR_PASSWORD
_POINTS_PER_INCH = 72.0


class PdfPages:
    """The pages of one PDF, rendered lazily (one page in memory at a time) at ``dpi``.

    Opening checks the file at once, so an unreadable or encrypted PDF fails before any work is done.
    """

    def __init__(self, path: str | Path, dpi: float = 150.0, root: Path | None = None) -> None:
        self.path = Path(path)
        self.dpi = float(dpi)
        try:
            inputs.checked(self.path, limits.PDF_BYTES, root, "PDF")  # a regular file, inside root
            limits.check(self.dpi, limits.MAX_DPI, "dpi")
        except limits.LimitError:
            raise
        except AtsgError as exc:
            raise ManualError(exc.message, exc.path) from None
        with _open(self.path) as doc:
            self.count = len(doc)
        if self.count == 0:
            raise ManualError("the PDF has no pages", self.path)
        if self.count > limits.PDF_PAGES:
            raise limits.LimitError(f"{self.count:,} pages is over atsg's limit of {limits.PDF_PAGES:,} "
                                    "pages for a PDF", self.path)

    def __len__(self) -> int:
        return self.count

    def __iter__(self) -> Iterator[Page]:
        with _open(self.path) as doc:
            for i in range(self.count):
                yield Page(i + 1, f"page-{i + 1:03d}", self.render(doc, i), str(self.path), dpi=self.dpi)

    def page(self, number: int) -> Page:
        """Return page ``number`` (1-based) alone."""
        if not 1 <= number <= self.count:
            raise ManualError(f"page {number} is not in the PDF (it has {self.count})", self.path)
        with _open(self.path) as doc:
            return Page(number, f"page-{number:03d}", self.render(doc, number - 1), str(self.path), dpi=self.dpi)

    def render(self, doc: pdfium.PdfDocument, index: int) -> Pixels:
        try:
            page = doc[index]
            w, h = page.get_size()
            scale = self.dpi / _POINTS_PER_INCH
            # Refused before PDFium allocates it: a 553-byte PDF may ask for a 20,000-point page.
            limits.check(w * scale * (h * scale), limits.PAGE_PIXELS,
                         f"page {index + 1} of {w / 72:.1f} x {h / 72:.1f} inches at {self.dpi:g} dpi: its pixels")
            bitmap = page.render(scale=self.dpi / _POINTS_PER_INCH, fill_color=(255, 255, 255, 255),
                                 rev_byteorder=True)
            pixels = as_rgb(np.array(bitmap.to_numpy(), dtype=np.uint8, copy=True))
        except AtsgError as exc:
            raise exc.with_path(self.path) from None
        except pdfium.PdfiumError as exc:
            raise ManualError(f"page {index + 1} cannot be rendered: {exc}", self.path) from None
        return pixels


class _open:  # lower case: used like open()
    """Open a PDF, turning PDFium's failures into one-line :class:`ManualError`s."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.doc: pdfium.PdfDocument | None = None

    def __enter__(self) -> pdfium.PdfDocument:
        try:
            self.doc = pdfium.PdfDocument(str(self.path))
        except pdfium.PdfiumError as exc:
            if getattr(exc, "err_code", None) == _PASSWORD:
                raise ManualError("the PDF is encrypted (it needs a password); save an unprotected copy",
                                  self.path) from None
            raise ManualError("not a readable PDF (PDFium cannot load it)", self.path) from None
        except OSError as exc:
            raise ManualError(f"cannot read: {exc.strerror}", self.path) from None
        return self.doc

    def __exit__(self, *exc: object) -> None:
        if self.doc is not None:
            self.doc.close()
