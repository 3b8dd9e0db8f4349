"""The ATSG drawn as the paper draws it: object nodes blue, motion nodes red, hand nodes green.

:func:`dot_source` writes the graph as DOT text (one ``cluster_<i>`` per instruction image, a legend as
the graph's label); :func:`draw` lays it out top to bottom with Graphviz ``dot`` through pygraphviz,
whose wheel bundles Graphviz, and returns the SVG or PNG bytes. Nodes that the method put where no
detection was (regrouped or count-added units) get an orange border and a line saying so, so the
drawing answers "why is this node here?" at a glance; every node's ``note`` is its SVG tooltip.

The DOT text follows the order of ``graph.nodes`` and ``graph.edges`` only, so the same graph always
gives the same drawing.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from ..model import Atsg, Counts, Node, NodeKind, UnitOrigin

FORMATS = ("svg", "png")

# kind -> (shape, border colour, fill colour); the paper's blue, red and green.
STYLES: dict[NodeKind, tuple[str, str, str]] = {
    NodeKind.OBJECT: ("box", "#1f5fbf", "#dbe8fb"),
    NodeKind.MOTION: ("box", "#c62828", "#fbe0e0"),
    NodeKind.HAND: ("ellipse", "#2e7d32", "#dff3e0"),
}
MARK_COLOR = "#e66100"  # orange: a node the method added or moved
# origin -> DOT style of the border that marks it
MARKS: dict[str, str] = {UnitOrigin.REGROUPED.value: "dashed", UnitOrigin.COUNT_ADDED.value: "bold"}
HOLDING = "holding"
_HOLDING_COLOR = "#81c784"
_HOLDING_EDGE = f'color="{_HOLDING_COLOR}", style=dashed'
MAX_PNG_SIDE = 32000
MAX_PNG_PIXELS = 40_000_000
SINGLE_PASS_BUDGET = 1600  # sum over holding hands of (edges)^2 that one dot pass lays out in ~0.5 s
FONT = "sans-serif"
_PARTS_PER_LINE = 3  # keeps a finished product's label from becoming one very wide line


# What Graphviz cannot take in a string: control characters (NUL ends its input: "DotError: Invalid
# Input") and lone surrogates (not encodable to UTF-8); each is drawn as U+FFFD.
_UNDRAWABLE = {i: "\ufffd" for i in (*range(0x20), 0x7F, *range(0xD800, 0xE000))} | {ord("\n"): " "}


def _q(text: str) -> str:
    """Return ``text`` as a quoted DOT string whose backslashes and quotes stand for themselves."""
    if not text.isprintable():
        text = text.translate(_UNDRAWABLE)
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _label(lines: Iterable[str]) -> str:
    """Return a quoted multi-line DOT label (``\\n`` between lines, each line escaped)."""
    return "\\n".join(_q(line)[1:-1] for line in lines)


def _parts_lines(parts: Counts) -> list[str]:
    items = [f"{t} {n}" for t, n in parts]
    return [", ".join(items[i:i + _PARTS_PER_LINE]) for i in range(0, len(items), _PARTS_PER_LINE)]


def _mark_line(node: Node, detected_in: dict[str, int]) -> str:
    if node.origin == UnitOrigin.REGROUPED.value:
        src = detected_in.get(node.id)
        return "(regrouped" + ("" if src is None else f" from image {src}") + ")"
    return "(count-added)"


def _node_stmt(node: Node, detected_in: dict[str, int], tips: dict[str, str]) -> str:
    shape, border, fill = STYLES[node.kind]
    lines = [node.name]
    if node.kind is NodeKind.OBJECT:
        lines.extend(_parts_lines(node.parts))
    classes, styles, extra = [node.kind.value], ["filled"], []
    mark = MARKS.get(node.origin)
    if mark is not None:
        lines.append(_mark_line(node, detected_in))
        classes.append(node.origin)
        styles.append(mark)
        border = MARK_COLOR
        extra.append("penwidth=2.5")
    if node.origin == HOLDING:
        classes.append(HOLDING)
        extra.append("peripheries=2")
    if node.kind is NodeKind.MOTION:
        styles.append("rounded")
    attrs = [f"id={_q(node.id)}", f"class={_q(' '.join(classes))}", f"shape={shape}", f"color={_q(border)}",
             f"fillcolor={_q(fill)}", f"style={_q(','.join(styles))}", *extra, f'label="{_label(lines)}"',
             f"tooltip={_q(tips.get(node.id) or node.note or node.name)}"]
    return f"{_q(node.id)} [{', '.join(attrs)}];"


def _legend() -> str:
    """Return the legend as an HTML-like label: the node colours, then the marks."""
    def cell(text: str, kind: NodeKind | None = None, extra: str = "") -> str:
        if kind is None:
            return f'<TD {extra}>{text}</TD>'
        _, border, fill = STYLES[kind]
        return f'<TD BGCOLOR="{fill}" COLOR="{border}" {extra}>{text}</TD>'

    return (
        '<<TABLE BORDER="0" CELLBORDER="1" CELLSPACING="4" CELLPADDING="4">'
        '<TR><TD BORDER="0"><B>Legend</B></TD>'
        + cell("object node: main part,<BR/>its child parts below", NodeKind.OBJECT)
        + cell("motion node", NodeKind.MOTION)
        + cell("hand node: the hand that<BR/>handles the joined part", NodeKind.HAND)
        + cell("hand node, double border: the hand<BR/>that holds the main assembly", NodeKind.HAND)
        + "</TR><TR><TD BORDER=\"0\"></TD>"
        + cell("orange dashed: regrouped, a part drawn late,<BR/>moved to the image that joins its kind",
               extra=f'COLOR="{MARK_COLOR}" STYLE="dashed" BORDER="2" COLSPAN="2"')
        + cell("orange bold: count-added, a part no image showed,<BR/>added by the count check",
               extra=f'COLOR="{MARK_COLOR}" BORDER="3" COLSPAN="2"')
        + "</TR></TABLE>>"
    )


def _detected_in(graph: Atsg) -> dict[str, int]:
    """Return, for each regrouped node, the image its part was detected in (before the move)."""
    image_of = {inst.id: inst.image for inst in graph.instances}
    out: dict[str, int] = {}
    for node in graph.nodes:
        if node.origin == UnitOrigin.REGROUPED.value and node.instance is not None and node.instance in image_of:
            out[node.id] = image_of[node.instance]
    for unit in graph.units:
        if unit.origin is UnitOrigin.REGROUPED and unit.part_root in image_of:
            out[unit.motion_node] = image_of[unit.part_root]
    return out


def dot_source(graph: Atsg, *, leave_out: frozenset[tuple[str, str]] = frozenset()) -> str:
    """Return the DOT text of ``graph``'s drawing: one cluster per image that holds nodes, in image order,
    the edges of ``graph.edges`` but those in ``leave_out``, and the legend. Linear in the graph's size."""
    names = {im.image: im.name for im in graph.images}
    names.update((row.image, row.name) for row in graph.stats.images if row.image not in names)
    detected_in = _detected_in(graph)
    tips = {u.motion_node: u.provenance for u in graph.units}  # a motion says why its unit is here
    by_image: dict[int, list[Node]] = {}
    for node in graph.nodes:
        by_image.setdefault(node.image, []).append(node)

    out = [
        f"digraph {_q(graph.product)} {{",
        f'graph [rankdir=TB, fontname="{FONT}", fontsize=12, nodesep=0.25, ranksep=0.35, '
        'newrank=true, outputorder=edgesfirst, pad=0.2];',
        f'node [fontname="{FONT}", fontsize=11, margin="0.12,0.04"];',
        'edge [color="#606060", arrowsize=0.6];',
    ]
    loose: list[Node] = []
    for image in sorted(by_image):
        if image not in names:
            loose.extend(by_image[image])  # not an instruction image: drawn outside the clusters
            continue
        label = f"Image {image} ({names[image]})"
        out.append(f"subgraph cluster_{image} {{")
        out.append(f'graph [label={_q(label)}, labelloc=t, labeljust=l, style=rounded, color="#9e9e9e", '
                   f'id={_q(f"image{image}")}, class="image"];')
        out.extend(_node_stmt(node, detected_in, tips) for node in by_image[image])
        out.append("}")
    out.extend(_node_stmt(node, detected_in, tips) for node in loose)
    holding = {node.id for node in graph.nodes if node.origin == HOLDING}
    hands = {node.id for node in graph.nodes if node.kind is NodeKind.HAND}
    for edge in graph.edges:
        if edge in leave_out:
            continue
        source, target = edge
        # A holding hand feeds every motion of its chain: drawn light and dashed, so that its many
        # edges do not hide the chain itself.
        attrs = f" [{_HOLDING_EDGE}]" if source in holding else ' [color="#2e7d32"]' if source in hands else ""
        out.append(f"{_q(source)} -> {_q(target)}{attrs};")
    # Set last so that the clusters do not inherit the legend or its place.
    out.append(f"graph [labelloc=b, label={_legend()}];")
    out.append("}")
    return "\n".join(out) + "\n"


def deferred_edges(graph: Atsg) -> list[tuple[str, str]]:
    """Return the holding-hand edges to leave out of the ``dot`` layout and draw straight afterwards.

    ``dot`` turns an edge spanning k ranks into k virtual nodes, and a holding hand has an edge to
    every motion of its chain, so a chain of c units costs about c squared of them, and crossing
    minimisation on those grows faster still (doubling a chain's length multiplies its layout time many
    times over). The
    chains are taken shortest first while the sum of c squared stays within ``SINGLE_PASS_BUDGET``;
    each longer chain's holding hand keeps only its first edge in the layout (which places it at its
    chain's start), the others are returned.
    """
    holding = {node.id for node in graph.nodes if node.origin == HOLDING}
    fan: dict[str, int] = {}
    for source, _ in graph.edges:
        if source in holding:
            fan[source] = fan.get(source, 0) + 1
    spent = 0
    long_chains: set[str] = set()
    for hand, c in sorted(fan.items(), key=lambda item: item[1]):  # stable: ties keep the graph's order
        if spent + c * c <= SINGLE_PASS_BUDGET:
            spent += c * c
        else:
            long_chains.add(hand)
    seen: set[str] = set()
    out: list[tuple[str, str]] = []
    for source, target in graph.edges:
        if source in long_chains:
            if source in seen:
                out.append((source, target))
            seen.add(source)
    return out


def _png_dpi(width: float, height: float) -> float:
    """Return the PNG resolution for a layout of ``width`` x ``height`` points: 96 dpi, less when the
    bitmap would pass ``MAX_PNG_SIDE`` pixels a side (Cairo's limit, else it scales down with a warning)
    or ``MAX_PNG_PIXELS`` in all (a gigapixel PNG takes minutes to write and is unreadable anyway)."""
    inches_w, inches_h = max(width, 1.0) / 72, max(height, 1.0) / 72
    return min(96.0, MAX_PNG_SIDE / max(inches_w, inches_h), math.sqrt(MAX_PNG_PIXELS / (inches_w * inches_h)))


def drawings(graph: Atsg, formats: Iterable[str] = FORMATS) -> dict[str, bytes]:
    """Return ``graph`` drawn in each of ``formats`` ("svg", "png"), laid out once by Graphviz ``dot``.

    Layout time grows faster than linearly with the number of nodes (``benchmarks/build_scale.py``): the
    caller decides whether a graph is small enough to draw. Raises ValueError for another format.
    """
    wanted = list(formats)
    for fmt in wanted:
        if fmt not in FORMATS:
            raise ValueError(f"cannot draw as {fmt!r}: choose one of {', '.join(FORMATS)}")
    import pygraphviz  # imported here: only callers that draw pay for loading Graphviz

    later = deferred_edges(graph)
    agraph = pygraphviz.AGraph(string=dot_source(graph, leave_out=frozenset(later)))
    agraph.layout(prog="dot")
    if later:
        # Routed around obstacles these would cost more than the layout; straight lines cost nothing.
        agraph.graph_attr["splines"] = "line"
        for source, target in later:
            agraph.add_edge(source, target, color=_HOLDING_COLOR, style="dashed")
    width, height = (float(v) for v in str(agraph.graph_attr["bb"]).split(",")[2:])
    out: dict[str, bytes] = {}
    for fmt in sorted(wanted, key=FORMATS.index):  # SVG first: the PNG's dpi must not reach it
        if fmt == "png":
            agraph.graph_attr["dpi"] = f"{_png_dpi(width, height):.2f}"
        # After layout() pygraphviz renders with "nop2": the positions above, and the straight edges.
        out[fmt] = bytes(agraph.draw(format=fmt))
    return {fmt: out[fmt] for fmt in wanted}


def draw(graph: Atsg, fmt: str) -> bytes:
    """Return ``graph`` drawn by Graphviz ``dot`` as ``fmt`` ("svg" or "png") bytes; see :func:`drawings`,
    which lays out once for several formats."""
    return drawings(graph, (fmt,))[fmt]
