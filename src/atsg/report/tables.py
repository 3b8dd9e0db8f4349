"""The paper's Table II (nodes per image) and Table III (complemented parts per image) as HTML,
with the corrections and the warnings of the run.

Each image row carries ``data-image`` so that hovering it highlights that image's band in the graph;
a Table III figure shows the parts behind it (``screw 4``) in small print beside it.
"""

from __future__ import annotations

from html import escape

from ..model import Atsg, Counts, Totals

_II = (("object_nodes", "Object"), ("motion_nodes", "Motion"), ("hand_nodes", "Hand"))


SHOWN = 6  # part types printed beside a figure; a long manual's late images hold hundreds


def _parts(c: Counts) -> str:
    if not c:
        return ""
    top = sorted(c, key=lambda tc: (-tc[1], tc[0]))[:SHOWN]
    more = f", \u2026 {len(c) - SHOWN} more types" if len(c) > SHOWN else ""
    return '<span class="why">' + escape(", ".join(f"{t} {n}" for t, n in top)) + more + "</span>"


def _cells(t: Totals, parts: tuple[Counts, ...] | None) -> str:
    figures = (t.part_info_added, t.part_info_removed, t.count_added, t.count_removed)
    out = []
    for i, v in enumerate(figures):
        extra = _parts(parts[i]) if parts is not None else ""
        out.append(f'<td class="{"nz" if v else "z"}">{v}{extra}</td>')
    return "".join(out)


def table_ii(graph: Atsg) -> str:
    """Return Table II: the object, motion and hand nodes of each image and of the entire ATSG."""
    head = "".join(f"<th>{label}</th>" for _, label in _II)
    rows = [f'<tr data-image="{r.image}"><th scope="row">{r.image}<span class="why">{escape(r.name)}</span></th>'
            + "".join(f"<td>{getattr(r.totals, k)}</td>" for k, _ in _II) + "</tr>" for r in graph.stats.images]
    e = graph.stats.entire
    rows.append('<tr class="entire"><th scope="row">Entire ATSG</th>'
                + "".join(f'<td id="t2-{k}">{getattr(e, k)}</td>' for k, _ in _II) + "</tr>")
    return (f'<table id="table-ii"><caption>Table II · Node configuration</caption><thead><tr><th>Image</th>{head}'
            f'</tr></thead><tbody>{"".join(rows)}</tbody></table>')


def table_iii(graph: Atsg) -> str:
    """Return Table III: parts the method complemented, by part information and by total number."""
    rows = [f'<tr data-image="{r.image}"><th scope="row">{r.image}<span class="why">{escape(r.name)}</span></th>'
            + _cells(r.totals, (r.added_parts, r.removed_parts, r.count_added_parts, r.count_removed_parts))
            + "</tr>" for r in graph.stats.images]
    rows.append(f'<tr class="entire"><th scope="row">Entire ATSG</th>{_cells(graph.stats.entire, None)}</tr>')
    return ('<table id="table-iii"><caption>Table III · Complemented parts</caption><thead>'
            '<tr><th rowspan="2">Image</th><th colspan="2">Part information</th><th colspan="2">Total number</th></tr>'
            '<tr><th>Add</th><th>Remove</th><th>Add</th><th>Remove</th></tr></thead>'
            f'<tbody>{"".join(rows)}</tbody></table>')


def corrections(graph: Atsg) -> str:
    """Return the list of the corrections the method made, each with its reason."""
    if not graph.corrections:
        return '<p class="muted">No correction: every detection was used as it was.</p>'
    lone = {n.instance: n.id for n in graph.nodes if n.instance is not None}
    items = []
    for c in graph.corrections:
        node = lone.get(c.instance)
        attr = f' data-node="{escape(node)}"' if node else ""
        items.append(f'<li class="fix {escape(c.kind.value)}"{attr} data-image="{c.image}">'
                     f'<span class="tag {escape(c.kind.value)}">{escape(c.kind.value)}</span> '
                     f'<b>{escape(c.type)}</b> in image {c.image}: {escape(c.reason)}</li>')
    return f'<ul id="corrections" class="fixes">{"".join(items)}</ul>'


def warnings(graph: Atsg) -> str:
    """Return the run's warnings (and its verdict when it is not consistent)."""
    if not graph.warnings:
        return '<p class="muted" id="no-warnings">No warnings.</p>'
    items = "".join(f"<li>{escape(w)}</li>" for w in graph.warnings)
    return f'<ul id="warnings" class="warns">{items}</ul>'
