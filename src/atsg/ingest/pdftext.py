"""The words of a PDF page's text layer that lie inside its visible page box, in page pixels.

Pages cut from larger sheets carry hidden text outside the page box (a "1 2 3 4 5 6 7" on every page,
copies of the inventory); only text whose box lies inside the crop box is returned.
"""

from __future__ import annotations

from pathlib import Path

import pypdfium2 as pdfium

from ..errors import ManualError

_POINTS_PER_INCH = 72.0
TextBox = tuple[str, tuple[float, float, float, float]]


def page_words(path: str | Path, dpi: float) -> list[list[TextBox]]:
    """Return, per page, the text layer's words (split at white space) with their boxes in pixels at
    ``dpi`` (top-left origin), keeping only words inside the page's crop box."""
    scale = dpi / _POINTS_PER_INCH
    try:
        doc = pdfium.PdfDocument(str(path))
    except pdfium.PdfiumError:
        raise ManualError("not a readable PDF (PDFium cannot load it)", path) from None
    out: list[list[TextBox]] = []
    try:
        for i in range(len(doc)):
            page = doc[i]
            left, bottom, right, top = page.get_cropbox()
            textpage = page.get_textpage()
            words: list[TextBox] = []
            for r in range(textpage.count_rects()):
                x1, y1, x2, y2 = textpage.get_rect(r)
                if x1 < left - 1 or x2 > right + 1 or y1 < bottom - 1 or y2 > top + 1:
                    continue  # hidden text outside the visible page
                text = textpage.get_text_bounded(x1, y1, x2, y2).strip()
                if not text:
                    continue
                pieces = text.split()
                # A rect is one run of text; its words share it in proportion to their lengths.
                total = sum(len(p) for p in pieces) + len(pieces) - 1
                at = 0
                for p in pieces:
                    a, b = at / total, (at + len(p)) / total
                    at += len(p) + 1
                    words.append((p, ((x1 + a * (x2 - x1) - left) * scale, (top - y2) * scale,
                                      (x1 + b * (x2 - x1) - left) * scale, (top - y1) * scale)))
            out.append(words)
    finally:
        doc.close()
    return out
