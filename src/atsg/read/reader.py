"""Reading a whole manual: each page's words and containers, then steps, kinds, inventory, callouts.

:func:`read_manual` takes the pages as grey arrays (and optionally the PDF's text-layer words inside
each page) and returns a :class:`~.model.ManualText`; it is pure but for the recogniser's inference.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from .callouts import step_callouts
from .containers import containers
from .glyphs import Grey
from .inventory import items
from .model import INVENTORY, ManualText, PageText
from .ocr import Recognizer
from .pages import page_kinds
from .repeats import with_repeats
from .steps import find_steps, footer_top
from .words import Word, classify, read_words

TextBox = tuple[str, tuple[float, float, float, float]]


def text_words(boxes: Sequence[TextBox], dpi: float) -> list[Word]:
    """Return the text-layer words that are labels of ours (their kind from their text)."""
    out = []
    for text, box in boxes:
        shape = classify(text)
        if shape is None:
            continue
        kind, value = shape
        size = box[3] - box[1]
        out.append(Word(kind, value, box, 1.0, size, 0.0, 0.0, "text"))
    return out


def read_manual(greys: Sequence[Grey], dpi: float, recognizer: Recognizer,
                text: Sequence[Sequence[TextBox]] | None = None,
                page_done: Callable[[], None] | None = None) -> ManualText:
    """Return what the pages say (see :mod:`atsg.read`)."""
    pages: list[PageText] = []
    bottoms: list[int] = []
    for i, g in enumerate(greys):
        layer = text_words(text[i], dpi) if text is not None else []
        # Text-layer numbers are not known bold: a step number only ever comes from the pixels.
        layer = [w for w in layer if w.kind != "number"]
        bottom = footer_top(g, dpi)
        # The footer's page number and print codes ("AA-568479-2") are no labels of the drawings.
        words = [w for w in read_words(g, dpi, recognizer, layer) if w.centre[1] < bottom]
        pages.append(PageText(i + 1, (int(g.shape[1]), int(g.shape[0])), tuple(words), tuple(containers(g, dpi))))
        bottoms.append(bottom)
        if page_done is not None:
            page_done()
    steps = with_repeats(find_steps(pages, bottoms), pages, greys, dpi)
    kinds = page_kinds(pages, steps)
    found = []
    for p, k, g in zip(pages, kinds, greys, strict=True):
        if k.kind == INVENTORY:
            found.extend(items(p.number, g, dpi, p.words, p.containers))
    calls = []
    for s in steps:
        p = pages[s.page - 1]
        # The repeat mark ("2x" beside the step) is no callout.
        words = [w for w in p.words if s.repeat_mark is None or w.box != s.repeat_mark]
        calls.extend(step_callouts(s, words, p.containers, dpi, p.size[0]))
    return ManualText(tuple(pages), tuple(kinds), tuple(steps), tuple(found), tuple(calls), dpi)
