"""The ATSG drawing as SVG markup: band outlines, and per band its edges then its nodes (so edges run
under the nodes).

Colours and line styles live in the report's stylesheet (by class) and shapes in ``<defs>``, so the
markup stays small: a thousand-image manual draws tens of thousands of elements. Element classes:
``nd`` a node drawn for real (``id="n-<node id>"``), ``px`` a proxy (``data-ref``), ``ko``/``km``/``kh``
object/motion/hand, ``mr``/``ma`` regrouped/count-added, ``e`` an edge with ``data-s``/``data-t``
(its ATSG edge), ``hand``/``hold`` for a hand's edges.
"""

from __future__ import annotations

from dataclasses import dataclass
from html import escape

from ..model import Atsg, Node, NodeKind
from .layout import BOT, BUS, MID, Band, Layout, Place, part_totals

SIZE = {NodeKind.OBJECT: (106.0, 40.0), NodeKind.MOTION: (90.0, 38.0), NodeKind.HAND: (98.0, 30.0)}
KIND = {NodeKind.OBJECT: "ko", NodeKind.MOTION: "km", NodeKind.HAND: "kh"}
MAX_CHARS = {NodeKind.OBJECT: 14, NodeKind.MOTION: 11, NodeKind.HAND: 13}
MARK = {"regrouped": "mr", "count-added": "ma"}


def _f(v: float) -> str:
    return f"{v:.0f}" if v == int(v) else f"{v:.1f}"


def _label(text: str, kind: NodeKind) -> str:
    limit = MAX_CHARS[kind]
    return escape(text if len(text) <= limit else text[: limit - 1] + "\u2026")


# The three shapes, drawn once in <defs> around (0, 0) and placed by <use>: a node is a few bytes.
_DEFS = ('<rect id="so" x="-53" y="-20" width="106" height="40" rx="9"/>'
         '<ellipse id="sm" rx="45" ry="19"/>'
         '<polygon id="sh" points="-40,-15 40,-15 49,0 40,15 -40,15 -49,0"/>')  # a flat hexagon, like a tool tag
_USE = {NodeKind.OBJECT: '<use href="#so"/>', NodeKind.MOTION: '<use href="#sm"/>', NodeKind.HAND: '<use href="#sh"/>'}


def _subtitle(n: Node, p: Place, band_of: dict[str, int], totals: dict[str, int]) -> str:
    if p.proxy:
        return f"from image {band_of.get(n.id, n.image)}"
    k = totals.get(n.id, 0) if n.kind is NodeKind.OBJECT else 0
    if k:
        return f"+{k} part{'s' if k != 1 else ''}"
    if n.kind is NodeKind.HAND and n.origin == "holding":
        return "holding"
    return ""


def _node(n: Node, p: Place, band_of: dict[str, int], totals: dict[str, int]) -> str:
    kind = KIND[n.kind]
    mark = MARK.get(n.origin, "")
    cls = f"{'px' if p.proxy else 'nd'} {kind}{' ' + mark if mark else ''}"
    ident = f'data-ref="{escape(n.id)}"' if p.proxy else f'id="n-{escape(n.id)}"'
    sub = _subtitle(n, p, band_of, totals)
    if sub:
        text = f'<text y="-6">{_label(n.name, n.kind)}</text><text class="s" y="9">{escape(sub)}</text>'
    else:
        text = f"<text>{_label(n.name, n.kind)}</text>"
    badge = ""
    if mark:
        w, h = SIZE[n.kind]
        bx, by = _f(w / 2 - 6), _f(2 - h / 2)
        badge = f'<circle class="bd" cx="{bx}" cy="{by}" r="8"/><text class="bt" x="{bx}" y="{by}">' \
                f'{"R" if mark == "mr" else "+"}</text>'
    return f'<g class="{cls}" {ident} transform="translate({_f(p.x)},{_f(p.y)})">{_USE[n.kind]}{text}{badge}</g>'


def _edge_path(a: Place, ka: NodeKind, b: Place, kb: NodeKind, style: str) -> str:
    """Return the path data of an edge from place ``a`` to place ``b``."""
    wa, ha = SIZE[ka]
    wb, hb = SIZE[kb]
    if style == "hold" and abs((a.y - b.y) - (BOT - MID)) < 1e-6 and b.x > a.x:
        bus = b.y - MID + BUS  # the band's bus, under its hands
        rise = b.x - 66
        return (f"M{_f(a.x)},{_f(a.y + ha / 2)}V{_f(bus)}H{_f(rise)}V{_f(b.y + 40)}"
                f"Q{_f(rise)},{_f(b.y + 16)} {_f(b.x - 36)},{_f(b.y + 11)}")
    if abs(a.y - b.y) < 1e-6:
        sx, ex = (a.x + wa / 2, b.x - wb / 2) if b.x >= a.x else (a.x - wa / 2, b.x + wb / 2)
        return f"M{_f(sx)},{_f(a.y)}H{_f(ex)}"
    if abs(a.x - b.x) < 1e-6:
        sy, ey = (a.y + ha / 2, b.y - hb / 2) if b.y >= a.y else (a.y - ha / 2, b.y + hb / 2)
        return f"M{_f(a.x)},{_f(sy)}V{_f(ey)}"
    down = b.y > a.y
    sy = a.y + (ha / 2 if down else -ha / 2)
    ey = b.y + (-hb / 2 if down else hb / 2)
    my = (sy + ey) / 2
    return f"M{_f(a.x)},{_f(sy)}C{_f(a.x)},{_f(my)} {_f(b.x)},{_f(my)} {_f(b.x)},{_f(ey)}"


def _band(band: Band) -> str:
    """Return the band's outline and its number (shown when zoomed out): drawn at once, whatever the zoom."""
    x, y = band.x, band.y
    out = [f'<g class="band" id="b-{band.image}" data-image="{band.image}">',
           f'<rect class="bg" x="{_f(x)}" y="{_f(y)}" width="{_f(band.width)}" height="{_f(band.height)}" rx="14"/>',
           f'<text class="bf" x="{_f(x + band.width / 2)}" y="{_f(y + band.height / 2)}">{band.image}</text>']
    if not band.places:
        out.append(f'<text class="bl" x="{_f(x + 16)}" y="{_f(y + 30)}">Image {band.image}</text>'
                   f'<text class="bn" x="{_f(x + band.width / 2)}" y="{_f(y + band.height / 2)}" '
                   'text-anchor="middle" dominant-baseline="central">no unit: this image adds nothing to the graph'
                   '</text>')
    out.append("</g>")
    return "".join(out)


def _content(band: Band, nodes: dict[str, Node], band_of: dict[str, int], totals: dict[str, int]) -> str:
    """Return the band's labels, edges and nodes: the page mounts them when the band comes into view.

    Edges carry their ATSG edge (``data-s``, ``data-t``); a unit's edges are those that touch its motion."""
    n = len(band.units)
    x, y = band.x, band.y
    out = ['<g class="bc">',
           f'<text class="bl" x="{_f(x + 16)}" y="{_f(y + 30)}">Image {band.image}</text>',
           f'<text class="bn" x="{_f(x + 16)}" y="{_f(y + 50)}">{_label(band.name, NodeKind.HAND)}</text>',
           f'<text class="bn" x="{_f(x + 16)}" y="{_f(y + 68)}">{n} unit{"s" if n != 1 else ""}</text>']
    for e in band.edges:
        a, b = band.places[e.a], band.places[e.b]
        d = _edge_path(a, nodes[a.ref].kind, b, nodes[b.ref].kind, e.style)
        style = "" if e.style == "flow" else " " + e.style
        out.append(f'<path class="e{style}" d="{d}" data-s="{escape(e.source)}" data-t="{escape(e.target)}"/>')
    out.extend(_node(nodes[p.ref], p, band_of, totals) for p in band.places)
    out.append("</g>")
    # single quotes: the markup travels inside a JSON string, where every double quote costs an escape;
    # escape() has already turned any quote inside a value into an entity
    return "".join(out).replace('"', "'")


@dataclass(frozen=True, slots=True)
class Drawing:
    """The ``<svg>`` with every band's outline, and each band's nodes and edges as markup to mount
    (by image number): a browser parses and paints only the bands in view, so a drawing of a thousand
    images opens as fast as one of ten."""

    svg: str
    bands: dict[int, str]


def draw(graph: Atsg, lay: Layout) -> Drawing:
    """Return the drawing of ``graph`` at ``lay``."""
    nodes = {n.id: n for n in graph.nodes}
    band_of = {p.ref: band.image for band in lay.bands for p in band.places if not p.proxy}
    w, h = max(lay.width, 400.0), max(lay.height, 200.0)
    parts = [f'<svg id="graph" xmlns="http://www.w3.org/2000/svg" viewBox="-20 -20 {_f(w + 40)} {_f(h + 40)}">',
             '<defs><marker id="ar" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" '
             f'orient="auto-start-reverse"><path d="M0,0L10,5L0,10z"/></marker>{_DEFS}</defs>',
             '<g class="svg-pan-zoom_viewport" id="viewport">']
    parts.extend(_band(band) for band in lay.bands)
    for s, t in lay.extra:
        (x1, y1), (x2, y2) = lay.where[s], lay.where[t]
        parts.append(f'<path class="e extra" d="M{_f(x1)},{_f(y1)}L{_f(x2)},{_f(y2)}" '
                     f'data-s="{escape(s)}" data-t="{escape(t)}"/>')
    parts.append("</g></svg>")
    totals = part_totals(graph)
    return Drawing("".join(parts), {b.image: _content(b, nodes, band_of, totals) for b in lay.bands if b.places})
