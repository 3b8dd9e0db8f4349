"""A minimal PDF writer for page images: one greyscale image per page, losslessly compressed.

Pillow's own PDF writer stores greyscale pages as JPEG (blurring line art) and stamps the time into
the file; this one embeds each page's PNG data stream as is (the PDF ``FlateDecode`` filter with PNG
predictors reads it directly), so the PDF is as small as the PNGs, exact, and the same bytes for the
same pages. A page may also carry an invisible text layer (render mode 3, as scanned-and-read PDFs do),
in Helvetica (one of the PDF's standard fonts: nothing is embedded).
"""

from __future__ import annotations

import io
import math
import struct
from collections.abc import Sequence

from PIL import Image

from .ikea_record import TextRun


def _png_stream(img: Image.Image) -> bytes:
    """Return the concatenated IDAT data of ``img`` saved as an 8-bit greyscale PNG."""
    buf = io.BytesIO()
    img.convert("L").save(buf, format="PNG", optimize=True)
    data = buf.getvalue()
    pos, out = 8, bytearray()
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        if kind == b"IDAT":
            out += data[pos + 8:pos + 8 + length]
        pos += 12 + length
    return bytes(out)


# Helvetica's advance widths (thousandths of an em) for what manuals print; other characters use 556.
_WIDTHS = {**dict.fromkeys("0123456789", 556), "x": 500, " ": 278, "?": 556}


def _text_ops(run: TextRun, height_px: int, dpi: int) -> bytes:
    """Return the operators that write ``run`` invisibly (render mode 3) over its ink box."""
    x1, y1, x2, y2 = run.box
    a = math.radians(run.angle)
    c, s = abs(math.cos(a)), abs(math.sin(a))
    w, h = x2 - x1, y2 - y1
    if abs(c - s) > 1e-3:  # the unturned text's length and height from its turned ink box
        tw, th = (w * c - h * s) / (c * c - s * s), (h * c - w * s) / (c * c - s * s)
    else:
        tw, th = max(w, h), min(w, h) / 2
    tw, th = max(tw, 1.0), max(th, 1.0)
    pt = 72 / dpi
    size = th * pt / 0.72  # digits stand about 0.72 em tall
    natural = sum(_WIDTHS.get(ch, 556) for ch in run.text) / 1000 * size
    scale = 100 * tw * pt / natural if natural else 100.0
    cx, cy = (x1 + x2) / 2 * pt, (height_px - (y1 + y2) / 2) * pt
    ca, sa = math.cos(a), math.sin(a)
    ox, oy = cx - (ca * tw * pt - sa * th * pt) / 2, cy - (sa * tw * pt + ca * th * pt) / 2
    text = run.text.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)")
    return (b"BT 3 Tr /F1 %.3f Tf %.2f Tz %.5f %.5f %.5f %.5f %.3f %.3f Tm (" % (size, scale, ca, sa, -sa, ca, ox, oy)
            + text.encode("latin-1") + b") Tj ET")


def pdf_bytes(pages: Sequence[Image.Image], dpi: int, texts: Sequence[Sequence[TextRun]] | None = None) -> bytes:
    """Return a PDF with one page per image, each page the image's size at ``dpi``; ``texts`` gives per
    page the text its invisible text layer holds (none without it: every number is pixels only)."""
    objects: list[bytes] = []

    def add(body: bytes) -> int:
        objects.append(body)
        return len(objects)

    catalog = add(b"")  # filled in once the page tree's number is known
    tree = add(b"")
    font = add(b"<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>") if texts else 0
    kids: list[int] = []
    for n, img in enumerate(pages):
        w, h = img.size
        data = _png_stream(img)
        image = add(b"<< /Type /XObject /Subtype /Image /Width %d /Height %d /ColorSpace /DeviceGray "
                    b"/BitsPerComponent 8 /Filter /FlateDecode /DecodeParms << /Predictor 15 /Colors 1 "
                    b"/BitsPerComponent 8 /Columns %d >> /Length %d >>\nstream\n" % (w, h, w, len(data))
                    + data + b"\nendstream")
        pw, ph = w * 72 / dpi, h * 72 / dpi
        content = b"q %.4f 0 0 %.4f 0 0 cm /Im0 Do Q" % (pw, ph)
        runs = texts[n] if texts else ()
        if runs:
            content += b"\n" + b"\n".join(_text_ops(r, h, dpi) for r in runs)
        stream = add(b"<< /Length %d >>\nstream\n" % len(content) + content + b"\nendstream")
        fonts = b" /Font << /F1 %d 0 R >>" % font if texts else b""
        kids.append(add(b"<< /Type /Page /Parent %d 0 R /MediaBox [0 0 %.4f %.4f] /Resources << /XObject "
                        b"<< /Im0 %d 0 R >>%s >> /Contents %d 0 R >>" % (tree, pw, ph, image, fonts, stream)))
    objects[catalog - 1] = b"<< /Type /Catalog /Pages %d 0 R >>" % tree
    objects[tree - 1] = (b"<< /Type /Pages /Count %d /Kids [" % len(kids) + b" ".join(b"%d 0 R" % k for k in kids)
                         + b"] >>")
    out = bytearray(b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n")
    offsets = []
    for i, body in enumerate(objects, start=1):
        offsets.append(len(out))
        out += b"%d 0 obj\n" % i + body + b"\nendobj\n"
    xref = len(out)
    out += b"xref\n0 %d\n0000000000 65535 f \n" % (len(objects) + 1)
    out += b"".join(b"%010d 00000 n \n" % off for off in offsets)
    out += b"trailer\n<< /Size %d /Root %d 0 R >>\nstartxref\n%d\n%%%%EOF\n" % (len(objects) + 1, catalog, xref)
    return bytes(out)
