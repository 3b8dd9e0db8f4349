"""Detection overlays: an instruction image with its detections drawn on it, as PNG bytes.

Each box carries its label and score. What the ATSG made of a detection shows in its colour: blue
for a detection the method used as it was, red for one removed by the count check, orange for one
whose unit was regrouped into an earlier image, purple for a stray part dropped, grey for one below
``--min-score``, pink for a candidate that decoding against the ATSG refused (with its reason).
Parts the count check *added* were never detected, so they have no box; a strip under the image
lists them, with the regrouped parts that moved into this image.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

from ..model import Atsg, CorrectionKind, Detection, Fate

DETECTED = (31, 119, 180)
REMOVED = (214, 39, 40)
REGROUPED = (255, 127, 14)
DROPPED = (148, 103, 189)
BELOW = (150, 150, 150)
ADDED = (44, 160, 44)
CALLOUT = (140, 86, 75)
PRINTED = (0, 0, 0)
REFUSED = (227, 119, 194)  # a candidate decoding refused (atsg.decode)


@dataclass(frozen=True, slots=True)
class Mark:
    """How to draw one detection: colour and the words after its label."""

    colour: tuple[int, int, int]
    note: str = ""


def marks_for(graph: Atsg, step: int, detections: Sequence[Detection]) -> tuple[list[Mark], list[str]]:
    """Return a mark per detection of instruction image ``step`` (1-based) and the lines of its strip.

    ``detections`` are the image's detections as detected, before ``min_score``; the ATSG's records
    index those that passed it.
    """
    kept = [i for i, d in enumerate(detections) if graph.min_score <= 0 or d.score >= graph.min_score]
    out = [Mark(BELOW, "below min-score") for _ in detections]
    for i in kept:
        out[i] = Mark(DETECTED)
    record = next((r for r in graph.images if r.image == step), None)
    instances = {s.id: s for s in graph.instances}
    lines: list[str] = []
    by_instance: dict[int, int] = {}
    if record is not None:
        for r in record.detections:
            if r.fate is Fate.NEW and r.position < len(kept):
                by_instance[r.instance] = kept[r.position]
    added: dict[str, int] = {}
    for c in graph.corrections:
        inst = instances.get(c.instance)
        own = inst is not None and inst.image == step and c.instance in by_instance
        if c.kind is CorrectionKind.ADDED and c.image == step:
            added[c.type] = added.get(c.type, 0) + 1
        elif c.kind is CorrectionKind.REMOVED and own:
            out[by_instance[c.instance]] = Mark(REMOVED, "removed (count)")
        elif c.kind is CorrectionKind.DROPPED and own:
            out[by_instance[c.instance]] = Mark(DROPPED, "dropped (stray)")
        elif c.kind is CorrectionKind.REGROUPED:
            if own:
                out[by_instance[c.instance]] = Mark(REGROUPED, f"regrouped to image {c.image}")
            if c.image == step and inst is not None and inst.image != step:
                lines.append(f"regrouped here: {c.type} detected in image {inst.image}")
    lines[:0] = [f"count-added: {n} x {t}" for t, n in sorted(added.items())]
    called: dict[str, int] = {}
    for d in detections:
        if d.origin == "callout":
            called[d.label] = called.get(d.label, 0) + 1
    lines[:0] = [f"from callouts: {n} x {t}" for t, n in sorted(called.items())]
    return out, lines


def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError):  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def _clipped(box: tuple[float, float, float, float], w: int, h: int) -> tuple[float, float, float, float]:
    """Return ``box`` within a margin of one image size around the ``w`` x ``h`` image (NaN as 0)."""
    def clip(v: float, size: int) -> float:
        return min(max(v, -float(size)), 2.0 * size) if v == v else 0.0

    return clip(box[0], w), clip(box[1], h), clip(box[2], w), clip(box[3], h)


def overlay(pixels: npt.NDArray[np.uint8], detections: Sequence[Detection], marks: Sequence[Mark] | None = None,
            lines: Sequence[str] = ()) -> bytes:
    """Return the PNG of ``pixels`` (RGB or grey) with ``detections`` boxed, labelled and scored in the
    colours of ``marks`` (blue when not given), and ``lines`` listed in a strip underneath."""
    base = Image.fromarray(pixels).convert("RGB")
    w, h = base.size
    size = max(11, min(w, h) // 45)
    font = _font(size)
    strip = (size + 6) * len(lines) + (6 if lines else 0)
    canvas = Image.new("RGB", (w, h + strip), "white")
    canvas.paste(base, (0, 0))
    draw = ImageDraw.Draw(canvas)
    width = max(2, min(w, h) // 400)
    for i, d in enumerate(detections):
        if d.box is None:
            continue
        mark = marks[i] if marks is not None else Mark(DETECTED)
        # Clipped to a margin around the image: a detector's box may be NaN or far outside (an ONNX
        # model's output), which Pillow cannot draw; NaN becomes the image's corner.
        x1, y1, x2, y2 = _clipped(d.box, w, h)
        draw.rectangle((x1, y1, x2, y2), outline=mark.colour, width=width)
        text = f"{d.label} {d.score:.2f}" + (f" - {mark.note}" if mark.note else "")
        tx, ty = x1, max(0.0, y1 - size - 4)
        left, top, right, bottom = draw.textbbox((tx, ty), text, font=font)
        draw.rectangle((left - 2, top - 1, right + 2, bottom + 1), fill=mark.colour)
        draw.text((tx, ty), text, fill="white", font=font)
    for k, line in enumerate(lines):
        y = h + 4 + k * (size + 6)
        colour = (ADDED if line.startswith("count-added") else CALLOUT if line.startswith("from callouts")
                  else PRINTED if line.startswith("printed step") else REGROUPED)
        draw.rectangle((4, y + 2, 4 + size, y + size), fill=colour)
        draw.text((size + 10, y), line, fill="black", font=font)
    buf = io.BytesIO()
    canvas.save(buf, format="PNG", optimize=False)
    return buf.getvalue()
