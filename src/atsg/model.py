"""Frozen values that cross module boundaries: the manual as read, and the ATSG as built.

Multisets of part types are ``Counts``: tuples of ``(type, n)`` pairs with ``n > 0``, sorted by
type name, so that equal multisets compare equal and every value here stays hashable.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum

from .frozen import fast_constructor

Box = tuple[float, float, float, float]
Counts = tuple[tuple[str, int], ...]

SCHEMA = "atsg/1"


def counts(items: Mapping[str, int] | Iterable[str]) -> Counts:
    """Return the canonical ``Counts`` of a mapping ``{type: n}`` or of an iterable of types."""
    if isinstance(items, Mapping):
        return tuple(sorted((k, v) for k, v in items.items() if v > 0))
    tally: dict[str, int] = {}
    for name in items:
        tally[name] = tally.get(name, 0) + 1
    return tuple(sorted(tally.items()))


def total(c: Counts) -> int:
    """Return the number of parts in a multiset."""
    return sum(n for _, n in c)


class Role(StrEnum):
    BODY = "body"
    FASTENER = "fastener"


class UnitOrigin(StrEnum):
    DETECTED = "detected"
    REGROUPED = "regrouped"
    COUNT_ADDED = "count-added"
    REPEATED = "repeated"  # a copy of a repeated step's units ("2x"; spec, "Repeated steps")


class ImageKind(StrEnum):
    """What an image of the manual shows: an assembly step, or a parts list (skipped by the method)."""

    STEP = "step"
    PARTS = "parts"


class NodeOrigin(StrEnum):
    """Where a node comes from: a lone part's object node as its instance came (detected, regrouped,
    count-added, repeated), a unit's motion node as its unit came, the joined part's hand node (``joined``), a
    chain's holding hand node (``holding``), and a unit's output (``built``)."""

    DETECTED = "detected"
    REGROUPED = "regrouped"
    COUNT_ADDED = "count-added"
    REPEATED = "repeated"
    JOINED = "joined"
    HOLDING = "holding"
    BUILT = "built"


class NodeKind(StrEnum):
    OBJECT = "object"
    MOTION = "motion"
    HAND = "hand"


class Fate(StrEnum):
    """What step of pass 1 made of one detection."""

    PRESENT = "present"  # matched the main part of a live assembly (step 1)
    INCORPORATED = "incorporated"  # matched a part an assembly already holds (step 2)
    NEW = "new"  # a new part instance (step 3)


class CorrectionKind(StrEnum):
    REGROUPED = "regrouped"
    REMOVED = "removed"
    ADDED = "added"
    DROPPED = "dropped"


# --- the manual as read ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Detection:
    """One detected part: ``label`` is a catalog type (aliases are resolved on reading). ``origin`` says
    what found it: ``detector``, or ``callout`` (added because a callout's "Nx" names that hardware in the
    step, where the detector found fewer; no box)."""

    label: str
    score: float = 1.0
    box: Box | None = None
    origin: str = "detector"


@dataclass(frozen=True, slots=True)
class Image:
    """One image of the manual; only ``ImageKind.STEP`` images take part in the method.

    ``repeat`` is how many times the manual says to do the step ("2x" beside it; spec, "Repeated
    steps"); ``step`` and ``page`` are its printed step number and its page, kept for display only.
    """

    name: str
    detections: tuple[Detection, ...] = ()
    kind: ImageKind = ImageKind.STEP
    repeat: int = 1
    step: int | None = None
    page: int | None = None


@dataclass(frozen=True, slots=True)
class Manual:
    """The ordered images of one manual, as a detector or a person saw them."""

    images: tuple[Image, ...]
    source: str = ""

    @property
    def steps(self) -> tuple[Image, ...]:
        """The instruction images, in order; the method numbers them 1, 2, ..."""
        return tuple(im for im in self.images if im.kind is ImageKind.STEP)

    def above(self, min_score: float) -> Manual:
        """Return the manual without detections scoring below ``min_score``."""
        if min_score <= 0:
            return self
        return Manual(
            tuple(
                Image(im.name, tuple(d for d in im.detections if d.score >= min_score), im.kind, im.repeat,
                      im.step, im.page)
                for im in self.images
            ),
            self.source,
        )


# --- the ATSG as built ----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Instance:
    """One physical part; ``image`` and ``position`` locate its detection (0 and -1 when count-added)."""

    id: int
    type: str
    image: int
    position: int
    score: float
    origin: UnitOrigin = UnitOrigin.DETECTED


@dataclass(frozen=True, slots=True)
class DetectionRecord:
    """What the method made of one detection: its fate and the instance (or assembly root) it stands for."""

    position: int
    label: str
    score: float
    box: Box | None
    fate: Fate
    instance: int


@dataclass(frozen=True, slots=True)
class ImageRecord:
    """One instruction image: its name, its detections' fates, how many fell below ``min_score``, and
    the image's ``repeat`` and printed ``step`` as read (see :class:`Image`)."""

    image: int
    name: str
    detections: tuple[DetectionRecord, ...]
    below_min_score: int = 0
    repeat: int = 1
    step: int | None = None


@dataclass(frozen=True, slots=True)
class Unit:
    """One assembly unit: two inputs, one motion, one output, and the hand nodes it uses.

    ``main_root`` and ``part_root`` are the instances whose assemblies are joined; the ``*_input``,
    ``output``, ``motion_node``, ``hand_node`` and ``holding_node`` fields are node ids.
    ``provenance`` says in words why the unit is here.
    """

    id: str
    image: int
    motion: str
    main: str
    part: str
    hand: str
    origin: UnitOrigin
    main_root: int
    part_root: int
    main_input: str
    part_input: str
    output: str
    motion_node: str
    hand_node: str
    holding_node: str
    provenance: str


@dataclass(frozen=True, slots=True)
class Node:
    """A graph node. Object nodes carry child-part information: ``name`` is the main part's type and
    ``parts`` the subordinate parts. ``instance`` is set on the object node of a lone part."""

    id: str
    kind: NodeKind
    name: str
    image: int
    parts: Counts = ()
    instance: int | None = None
    origin: NodeOrigin = NodeOrigin.DETECTED
    note: str = ""


@dataclass(frozen=True, slots=True)
class Correction:
    """A change the method made to what was detected, with the image it is counted in and why."""

    kind: CorrectionKind
    type: str
    image: int
    instance: int
    reason: str


@dataclass(frozen=True, slots=True)
class Totals:
    """The figures of Table II (nodes) and Table III (complemented parts)."""

    object_nodes: int = 0
    motion_nodes: int = 0
    hand_nodes: int = 0
    part_info_added: int = 0
    part_info_removed: int = 0
    count_added: int = 0
    count_removed: int = 0


@dataclass(frozen=True, slots=True)
class ImageStats:
    """One image's row of Tables II and III, with the parts behind each Table III figure."""

    image: int
    name: str
    totals: Totals
    added_parts: Counts = ()
    removed_parts: Counts = ()
    count_added_parts: Counts = ()
    count_removed_parts: Counts = ()


@dataclass(frozen=True, slots=True)
class Stats:
    images: tuple[ImageStats, ...]
    entire: Totals


@dataclass(frozen=True, slots=True)
class Final:
    """The finished product: the main part's type and every part it holds (main included)."""

    main: str
    parts: Counts


@dataclass(frozen=True, slots=True)
class Atsg:
    """A built Assembly Task Sequence Graph; ``consistent`` is False when it did not converge to one
    product with the catalog's counts, and ``warnings`` then says why."""

    product: str
    consistent: bool
    units: tuple[Unit, ...]
    nodes: tuple[Node, ...]
    edges: tuple[tuple[str, str], ...]
    instances: tuple[Instance, ...]
    images: tuple[ImageRecord, ...]
    stats: Stats
    final: Final | None
    corrections: tuple[Correction, ...] = ()
    warnings: tuple[str, ...] = ()
    min_score: float = 0.0
    schema: str = field(default=SCHEMA)


# --- fast constructors ----------------------------------------------------------------------------
# For the loops that make these by the hundred thousand (reading detections, pass 1, the rebuild, reading
# atsg.json): the same arguments and the same frozen values as calling the class, at a fifth of the cost
# (see frozen.py).

new_detection = fast_constructor(Detection)
new_instance = fast_constructor(Instance)
new_record = fast_constructor(DetectionRecord)
new_unit = fast_constructor(Unit)
new_node = fast_constructor(Node)
