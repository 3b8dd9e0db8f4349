"""Where every node of an ATSG sits in the report's drawing: one band per instruction image.

Inside a band each assembly chain runs left to right on the middle row (main input, motion, output,
motion, output, ...), the joined part of each motion sits above it and its hand below it, and the
chain's holding hand sits below the chain's first object. A node drawn in one band but used in
another (an assembly built in image 2 and joined in image 6, a holding hand that keeps holding) is
drawn once, in its own band, and stands in the other band as a *proxy*: a dashed copy that points at
it. So every drawn edge stays inside its band, and the drawing grows linearly with the manual
(no crossing-minimisation pass, which is what makes Graphviz slow on large graphs).

Bands are stacked in columns, newspaper style, so that a manual of a thousand images still has an
overview of a sensible aspect ratio. Everything here is pure: coordinates in SVG user units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..model import Atsg, Node, Unit

COL = 124.0  # width of one column of nodes
GUTTER = 132.0  # left margin of a band, for its label
PAD = 14.0  # space between bands
TOP, MID, BOT = 34.0, 104.0, 170.0  # rows: joined parts, the chain, hands
BUS = 204.0  # the line under the hands that carries the holding hand's edges
BAND_H = 226.0
EMPTY_H = 84.0  # a band without units
COLUMN_GAP = 80.0
ASPECT = 2.0  # wanted width / height of the whole drawing (the graph pane is wide)


@dataclass(frozen=True, slots=True)
class Place:
    """One drawn node: ``ref`` is the ATSG node it is (itself) or stands for (a proxy)."""

    ref: str
    x: float
    y: float
    proxy: bool = False


@dataclass(frozen=True, slots=True)
class Edge:
    """One drawn edge between two places (indices into ``Band.places``), of ATSG edge ``source -> target``.

    ``style`` is ``flow`` (object to motion to object), ``hand`` (a joined hand) or ``hold`` (a holding
    hand, routed along the band's bus)."""

    a: int
    b: int
    source: str
    target: str
    unit: str
    style: str


@dataclass(frozen=True, slots=True)
class Band:
    """One instruction image's strip; ``x``, ``y`` is its top-left corner, ``width`` its own width."""

    image: int
    name: str
    x: float
    y: float
    width: float
    height: float
    places: tuple[Place, ...]
    edges: tuple[Edge, ...]
    units: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Layout:
    bands: tuple[Band, ...]
    width: float
    height: float
    # Where each ATSG node is drawn for real (absolute coordinates): for panning to it.
    where: dict[str, tuple[float, float]]
    # ATSG edges that no unit explains, drawn between the real places (none in a well-formed graph).
    extra: tuple[tuple[str, str], ...]


class _BandBuilder:
    """Places one band's nodes, column by column, in the order of its units."""

    def __init__(self, image: int, nodes: dict[str, Node], home: dict[str, int]) -> None:
        self.image = image
        self.nodes = nodes
        self.home = home
        self.places: list[Place] = []
        self.index: dict[str, int] = {}  # ref -> its place in this band (real or proxy)
        self.edges: list[Edge] = []
        self.col = 0

    def put(self, ref: str, col: float, row: float) -> int:
        """Return the place of ``ref`` in this band, placing it (for real, or as a proxy) if it is new."""
        found = self.index.get(ref)
        if found is not None:
            return found
        proxy = self.home.get(ref, self.image) != self.image
        self.places.append(Place(ref, GUTTER + col * COL + COL / 2, row, proxy))
        self.index[ref] = len(self.places) - 1
        return self.index[ref]

    def add_unit(self, u: Unit, chained: bool) -> None:
        if not chained:
            if self.col > 0:
                self.col += 1  # a gap before a new chain
            self.put(u.main_input, self.col, MID)
            self.put(u.holding_node, self.col, BOT)
            self.col += 1
        elif u.holding_node not in self.index:
            self.put(u.holding_node, self.col - 1, BOT)
        main = self.index[u.main_input]
        motion = self.put(u.motion_node, self.col, MID)
        part = self.put(u.part_input, self.col, TOP)
        hand = self.put(u.hand_node, self.col, BOT)
        hold = self.index[u.holding_node]
        self.col += 1
        out = self.put(u.output, self.col, MID)
        self.col += 1  # the output's column; the next unit's motion goes in the one after it
        m = u.motion_node
        self.edges += [
            Edge(main, motion, u.main_input, m, u.id, "flow"),
            Edge(part, motion, u.part_input, m, u.id, "flow"),
            Edge(hand, motion, u.hand_node, m, u.id, "hand"),
            Edge(hold, motion, u.holding_node, m, u.id, "hold"),
            Edge(motion, out, m, u.output, u.id, "flow"),
        ]

    def add_leftovers(self, refs: list[str]) -> None:
        """Place nodes of this image that none of its units uses (they are used elsewhere) at the end."""
        if refs and self.col > 0:
            self.col += 1
        for ref in refs:
            self.put(ref, self.col, TOP)
            self.col += 1


def part_totals(graph: Atsg) -> dict[str, int]:
    """Return the number of subordinate parts of every object node, in time linear in the graph.

    An output holds its main input's parts, the joined input and the joined input's parts; summing
    each node's own multiset instead would cost the product of nodes and part types.
    """
    totals: dict[str, int] = {n.id: sum(c for _, c in n.parts) for n in graph.nodes if n.instance is not None}
    parts = {n.id: n.parts for n in graph.nodes}
    for u in graph.units:
        a, b = totals.get(u.main_input), totals.get(u.part_input)
        if a is None:
            a = totals[u.main_input] = sum(c for _, c in parts.get(u.main_input, ()))
        if b is None:
            b = totals[u.part_input] = sum(c for _, c in parts.get(u.part_input, ()))
        totals[u.output] = a + b + 1
    return totals


def _homes(graph: Atsg) -> dict[str, int]:
    """Return each node's band: its own image, or (for an image outside the manual) its first unit's."""
    images = {im.image for im in graph.images}
    home: dict[str, int] = {}
    for u in graph.units:
        for ref in (u.main_input, u.part_input, u.hand_node, u.holding_node, u.motion_node, u.output):
            home.setdefault(ref, u.image)
    first = min(images) if images else 1
    for n in graph.nodes:
        if n.image in images:
            home[n.id] = n.image
        else:
            home.setdefault(n.id, first)
    return home


def _columns(widths: list[float]) -> int:
    """Return how many columns of bands give the drawing the aspect ratio closest to ``ASPECT``."""
    n = len(widths)
    if n <= 1:
        return 1
    best, best_k = math.inf, 1
    widest = max(widths)
    for k in range(1, n + 1):
        rows = math.ceil(n / k)
        width = k * widest + (k - 1) * COLUMN_GAP
        height = rows * (BAND_H + PAD) - PAD
        score = abs(math.log(width / height / ASPECT))
        if score < best:
            best, best_k = score, k
        if width / height > ASPECT:
            break
    return best_k


def layout(graph: Atsg) -> Layout:
    """Return the drawing's layout of ``graph``: bands in image order, each with its places and edges."""
    nodes = {n.id: n for n in graph.nodes}
    home = _homes(graph)
    by_image: dict[int, list[Unit]] = {}
    for u in graph.units:
        by_image.setdefault(u.image, []).append(u)
    records = [(im.image, im.name) for im in graph.images]
    known = {i for i, _ in records}
    records += [(i, f"image {i}") for i in sorted(by_image) if i not in known]
    records.sort()

    built: list[_BandBuilder] = []
    for image, _ in records:
        b = _BandBuilder(image, nodes, home)
        previous: str | None = None
        for u in by_image.get(image, []):
            b.add_unit(u, chained=previous == u.main_input and u.main_input in b.index)
            previous = u.output
        built.append(b)
    leftovers: dict[int, list[str]] = {}
    for b in built:
        for p in b.places:
            if not p.proxy:
                nodes.pop(p.ref, None)
    for n in graph.nodes:
        if n.id in nodes:  # never placed for real: its own band did not use it
            leftovers.setdefault(home[n.id], []).append(n.id)
    for b in built:
        b.add_leftovers(leftovers.get(b.image, []))

    widths = [GUTTER + max(b.col, 2) * COL + 8 for b in built]
    k = _columns(widths)
    per = math.ceil(len(built) / k) if built else 1
    bands: list[Band] = []
    where: dict[str, tuple[float, float]] = {}
    x0, width, height = 0.0, 0.0, 0.0
    for c in range(k):
        chunk = list(zip(built[c * per:(c + 1) * per], records[c * per:(c + 1) * per], strict=True))
        if not chunk:
            break
        col_w = max(widths[c * per + i] for i in range(len(chunk)))
        y0 = 0.0
        for b, (image, name) in chunk:
            band_h = BAND_H if b.places else EMPTY_H
            places = tuple(Place(p.ref, p.x + x0, p.y + y0, p.proxy) for p in b.places)
            for p in places:
                if not p.proxy:
                    where[p.ref] = (p.x, p.y)
            bands.append(Band(image, name, x0, y0, col_w, band_h, places, tuple(b.edges),
                              tuple(dict.fromkeys(e.unit for e in b.edges))))
            height = max(height, y0 + band_h)
            y0 += band_h + PAD
        width = x0 + col_w
        x0 += col_w + COLUMN_GAP
    drawn = {(e.source, e.target) for b in bands for e in b.edges}
    extra = tuple(e for e in graph.edges if e not in drawn and e[0] in where and e[1] in where)
    return Layout(tuple(bands), width, height, where, extra)
