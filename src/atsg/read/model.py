"""What reading a manual gives: per page its words and containers, its kind; the printed steps with
their regions; the inventory's items; the callouts of each step. Frozen values, boxes in page pixels."""

from __future__ import annotations

from dataclasses import dataclass

from .containers import Container
from .words import Box, Word

COVER, TOOLS, INFO, INVENTORY, STEPS, END = "cover", "tools", "info", "inventory", "steps", "end"


@dataclass(frozen=True, slots=True)
class PageText:
    """One page as read: its number (1-based), size (w, h) in pixels, words and callout containers."""

    number: int
    size: tuple[int, int]
    words: tuple[Word, ...]
    containers: tuple[Container, ...]


@dataclass(frozen=True, slots=True)
class PageKind:
    """A page's kind (cover, info, inventory, steps, end) and why it was taken for one."""

    page: int
    kind: str
    reason: str


@dataclass(frozen=True, slots=True)
class Step:
    """A printed step: its number, page, the number's box, the step's region (x1, y1, x2, y2), and how
    many times it is done (``repeat``, from the "2x" beside it, whose box is ``repeat_mark``)."""

    number: int
    page: int
    mark: Box
    region: tuple[int, int, int, int]
    repeat: int = 1
    repeat_mark: Box | None = None


@dataclass(frozen=True, slots=True)
class Item:
    """An inventory item: page, drawing box, count (None: not read) and article (None: none printed),
    the boxes of its labels (to be cut out of its template), and whether it is taken for a tool (one
    supplied: an allen key, a jig) rather than a fastener."""

    page: int
    box: Box
    count: int | None
    article: str | None
    labels: tuple[Box, ...]
    tool: bool = False


@dataclass(frozen=True, slots=True)
class Callout:
    """A step's callout: its count ("Nx"), article (None: none printed beside it), the count label's box,
    and the container (zoom circle or frame) it labels, if one was found."""

    step: int
    page: int
    count: int
    article: str | None
    label: Box
    container: Container | None


@dataclass(frozen=True, slots=True)
class ManualText:
    """Everything read from a manual's pages."""

    pages: tuple[PageText, ...]
    kinds: tuple[PageKind, ...]
    steps: tuple[Step, ...]
    items: tuple[Item, ...]
    callouts: tuple[Callout, ...]
    dpi: float
