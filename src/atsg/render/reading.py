"""A page with what was read on it, as PNG bytes: step regions (green), step numbers, count labels and
article numbers (boxes with their reading), zoom circles and frames (orange), inventory items (blue)
and callouts (purple: the count label joined to what it labels)."""

from __future__ import annotations

import io

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

from ..read.containers import CIRCLE
from ..read.model import ManualText
from ..read.words import ARTICLE, COUNT

REGION = (44, 160, 44)
WORD = (214, 39, 40)
CONTAINER = (255, 127, 14)
ITEM = (31, 119, 180)
CALLOUT = (148, 103, 189)


def reading_overlay(pixels: npt.NDArray[np.uint8], read: ManualText, page: int) -> bytes:
    """Return the PNG of page ``page`` (1-based) with what ``read`` found on it drawn over it."""
    img = Image.fromarray(pixels).convert("RGB")
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=max(12, pixels.shape[0] // 70))
    p = read.pages[page - 1]
    for s in read.steps:
        if s.page == page:
            draw.rectangle(s.region, outline=REGION, width=4)
            draw.text((s.region[0] + 6, s.region[1] + 4),
                      f"step {s.number}" + (f", done {s.repeat} times" if s.repeat > 1 else ""), fill=REGION, font=font)
            if s.repeat_mark is not None:
                draw.rectangle(s.repeat_mark, outline=REGION, width=3)
    for k in p.containers:
        if k.kind == CIRCLE:
            draw.ellipse(k.box, outline=CONTAINER, width=3)
        else:
            draw.rectangle(k.box, outline=CONTAINER, width=3)
    for w in p.words:
        draw.rectangle(w.box, outline=WORD, width=2)
        text = f"{w.value}x" if w.kind == COUNT else w.value
        draw.text((w.box[0], w.box[3] + 1), text if w.kind in (COUNT, ARTICLE) else f"#{text}", fill=WORD, font=font)
    for it in read.items:
        if it.page == page:
            draw.rectangle(it.box, outline=ITEM, width=3)
            what = f"{it.count if it.count is not None else '?'}x {it.article or '-'}{' tool' if it.tool else ''}"
            draw.text((it.box[0], it.box[1] - 12), what, fill=ITEM, font=font)
    for c in read.callouts:
        if c.page == page and c.container is not None:
            a = ((c.label[0] + c.label[2]) / 2, (c.label[1] + c.label[3]) / 2)
            draw.line((a, c.container.centre), fill=CALLOUT, width=3)
            draw.text((c.container.centre[0], c.container.centre[1]), f"{c.count}x {c.article or '?'}",
                      fill=CALLOUT, font=font)
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()
