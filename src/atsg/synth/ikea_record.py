"""What the ``ikea`` layout drew where: the values its truth (``manual.json``) and text layer are made of.

Boxes are in page pixels (at the manual's dpi); a :class:`TextRun` outside the page box is a decoy that
only the PDF's text layer holds (as pages cut from larger sheets carry).
"""

from __future__ import annotations

from dataclasses import dataclass

from .callouts import Callout, DoDont

Box = tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class TextRun:
    """A printed string and the box of its ink, turned by ``angle`` degrees (anticlockwise)."""

    text: str
    box: Box
    angle: float = 0.0


@dataclass(frozen=True, slots=True)
class PageKind:
    page: int
    kind: str  # cover, info, tools, inventory, steps, end
    also: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class InventoryItem:
    """One item of the inventory: a catalog hardware type, or a tool in the box (``type`` None)."""

    type: str | None
    what: str
    count: int
    article: str
    fastener: bool
    page: int
    box: Box  # the drawing
    count_box: Box
    article_box: Box


@dataclass(frozen=True, slots=True)
class StepRecord:
    """One printed step: its number, where it lies (``region``, the ink of everything it holds), its
    "Nx" mark, callouts and do/don't insets."""

    number: int
    page: int
    region: Box
    number_box: Box
    repeat: int
    repeat_box: Box | None
    callouts: tuple[Callout, ...]
    insets: tuple[DoDont, ...]
    action: str | None = None  # what a step that joins nothing does (turn, tighten, look)


@dataclass(frozen=True, slots=True)
class IkeaRecord:
    pages: tuple[PageKind, ...]
    inventory: tuple[InventoryItem, ...]
    steps: tuple[StepRecord, ...]
    articles: dict[str, str]  # hardware type -> article number
    text: tuple[tuple[TextRun, ...], ...]  # per page: what its text layer holds (empty: no text layer)
    text_layer: bool
