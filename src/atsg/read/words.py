"""A page's printed labels as words: counts ("4x"), article numbers ("100001") and bold numbers.

The lines :mod:`.glyphs` finds are read by :class:`.ocr.Recognizer`; a reading is kept when the
recogniser is sure (:data:`MIN_SCORE`) and its constrained and free decodings agree, and when it has
one of the three shapes below. Words the PDF's text layer holds inside the visible page are merged in
(a text-layer word replaces the pixel reading it overlaps).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from .glyphs import BOLD, STEP_MM, Grey, Line, find_lines
from .ocr import Reading, Recognizer

COUNT = "count"
ARTICLE = "article"
NUMBER = "number"
MIN_SCORE = 0.6
# PP-OCR's strokes are thin for its 48 px input: a bold label printed large ("2x" by a step number, 36 px
# at 150 dpi) can lose a glyph there, and reads whole at about this height, so an unsure large line is
# looked at once more this small.
SMALL = 24
_SHAPES = ((COUNT, re.compile(r"^([1-9]\d{0,2})x$")), (ARTICLE, re.compile(r"^(\d{6})$")),
           (NUMBER, re.compile(r"^([1-9]\d?)$")))
Box = tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class Word:
    """A label read on a page: its kind (count, article, number), value ("4" for "4x"), box in page
    pixels, reading confidence, glyph size in pixels, stroke weight, reading angle, and where it came from
    (``ocr`` or ``text``, the PDF's text layer)."""

    kind: str
    value: str
    box: Box
    score: float
    size: float
    weight: float = 0.0
    angle: float = 0.0
    source: str = "ocr"

    @property
    def centre(self) -> tuple[float, float]:
        return (self.box[0] + self.box[2]) / 2, (self.box[1] + self.box[3]) / 2

    @property
    def number(self) -> int:
        return int(self.value)


def classify(text: str) -> tuple[str, str] | None:
    """Return (kind, value) for a label's text, or None when it is none of ours."""
    t = text.strip().lower().replace(" ", "")
    for kind, pattern in _SHAPES:
        m = pattern.match(t)
        if m:
            return kind, m.group(1)
    return None


def _word(line: Line, reading: Reading, dpi: float) -> Word | None:
    if not reading.agrees or reading.score < MIN_SCORE:
        return None
    shape = classify(reading.text)
    if shape is None:
        return None
    kind, value = shape
    if kind == NUMBER and (line.size < STEP_MM * dpi / 25.4 or line.weight < BOLD):
        return None  # a light or small number is a dimension, a date or a page number, not a step
    return Word(kind, value, tuple(float(v) for v in line.box), reading.score, line.size,  # type: ignore[arg-type]
                line.weight, line.angle)


def read_words(grey: Grey, dpi: float, recognizer: Recognizer, text: Sequence[Word] = ()) -> list[Word]:
    """Return the words of a grey page at ``dpi``: pixel readings, and ``text`` (text-layer words in
    page pixels) in place of the readings they overlap."""
    lines = find_lines(grey, dpi)
    # Read each line its first way round; only the unsure ones are read the other way, and small.
    first = recognizer.read([ln.crops[0] for ln in lines])
    again = [(i, c) for i, r in enumerate(first) if r.score < 0.95 or not r.agrees
             for c in (*lines[i].crops[1:], *_small(lines[i].crops[0]))]
    best = list(first)
    for (i, _), r in zip(again, recognizer.read([c for _, c in again]), strict=True):
        # A reading that is one of our labels beats one that is not ("x" alone: a digit lost), then the surer.
        if _rank(lines[i], r, dpi) > _rank(lines[i], best[i], dpi):
            best[i] = r
    words = [w for ln, r in zip(lines, best, strict=True) if (w := _word(ln, r, dpi)) is not None]
    if text:
        words = [w for w in words if not any(overlaps(w.box, t.box) for t in text)]
        words.extend(text)
    return sorted(words, key=lambda w: (w.box[1], w.box[0]))


def _rank(line: Line, reading: Reading, dpi: float) -> tuple[bool, bool, float]:
    return _word(line, reading, dpi) is not None, reading.agrees, reading.score


def _small(crop: Grey) -> tuple[Grey, ...]:
    """Return ``crop`` shrunk to :data:`SMALL` pixels high if it is much taller, else nothing."""
    h, w = crop.shape
    if h < 1.25 * SMALL:
        return ()
    small = cv2.resize(crop, (max(1, round(w * SMALL / h)), SMALL), interpolation=cv2.INTER_AREA)
    return (np.asarray(small, np.uint8),)


def overlaps(a: Box, b: Box) -> bool:
    """Return whether two boxes share any area."""
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
