"""``report.md``: what was built, how it compares with the paper's tables, and why every correction is there.

One pass over the units, the statistics and the corrections, each line appended to a list and joined
once, so that a manual of 10,000 images and 100,000 units reports in linear time.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from ..catalog import Catalog
from ..model import Atsg, Counts, ImageStats, Totals, UnitOrigin
from .tables import ENTIRE

_TABLE2 = (("Object nodes", "object_nodes"), ("Motion nodes", "motion_nodes"), ("Hand nodes", "hand_nodes"))
_TABLE3 = (("Part information: Add", "part_info_added"), ("Part information: Remove", "part_info_removed"),
           ("Total number of each part: Add", "count_added"),
           ("Total number of each part: Remove", "count_removed"))


# What a Markdown viewer would take as HTML: a tag, a comment or a declaration, and a character reference.
_HTML = re.compile(r"<(?=[A-Za-z/!?])|&(?=[#A-Za-z])")
_ENTITY = {"<": "&lt;", "&": "&amp;"}


def _cell(value: object) -> str:
    """Return ``value`` as the text of one Markdown table cell (pipes escaped, one line), with what would
    be HTML escaped: a part named ``<script>`` or ``<!--`` shows as its name, it does not become markup."""
    text = str(value)
    if "|" not in text and "\\" not in text and "\n" not in text and "<" not in text and "&" not in text:
        return text  # most cells: a few scans, no copies
    text = text.replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")
    return _HTML.sub(lambda m: _ENTITY[m.group()], text)


class _Cells(dict[str, str]):
    """Cell text by the text it shows, each distinct text escaped once: the units table of a large manual
    repeats a few thousand type, motion and hand names and image numbers over 100,000 rows, and escaping
    every cell again was most of the report's time. One per report, so nothing outlives it."""

    def __missing__(self, text: str) -> str:
        cell = self[text] = _cell(text)
        return cell


def _row(cells: Iterable[object], esc: _Cells | None = None) -> str:
    if esc is None:
        return "| " + " | ".join(_cell(c) for c in cells) + " |"
    return "| " + " | ".join([esc[c if type(c) is str else str(c)] for c in cells]) + " |"


def _header(names: Iterable[str], right: Iterable[bool]) -> list[str]:
    return [_row(names), "|" + "|".join("---:" if r else "---" for r in right) + "|"]


def _parts(c: Counts) -> str:
    return ", ".join(f"{t} {n}" for t, n in c) if c else "-"


def _figures(lines: list[str], graph: Atsg, columns: tuple[tuple[str, str], ...]) -> None:
    """Append one of the paper's tables: a row per image, then the entire ATSG in bold."""
    def values(t: Totals) -> list[int]:
        return [getattr(t, f) for _, f in columns]

    lines.extend(_header(["Image", "Name", *(h for h, _ in columns)], [True, False, *(True for _ in columns)]))
    esc = _Cells()
    lines.extend(_row([r.image, r.name, *values(r.totals)], esc) for r in graph.stats.images)
    lines.append(_row([f"**{ENTIRE}**", "", *(f"**{v}**" for v in values(graph.stats.entire))]))


def _final(lines: list[str], graph: Atsg, catalog: Catalog | None) -> None:
    lines.append("## Final product")
    lines.append("")
    if graph.final is None:
        lines.append("No unit was built, so there is no final product.")
        return
    have = dict(graph.final.parts)
    if catalog is not None:
        want = {p.name: p.count for p in catalog.parts}
        source = "the catalog"
    elif graph.consistent:
        # The builder calls a graph consistent only when its product holds every catalog count exactly.
        want = dict(have)
        source = "the catalog (equal: the graph is consistent)"
    else:
        want = {}
        source = "the catalog (not stored in the graph: see the warnings)"
    lines.append(f"Main part: **{_cell(graph.final.main)}**; its parts against {source}:")
    lines.append("")
    lines.extend(_header(["Part", "In the product", "Catalog", "Check"], [False, True, True, False]))
    for name in sorted(have.keys() | want.keys()):
        n, w = have.get(name, 0), want.get(name)
        mark = "" if w is None else ("ok" if n == w else f"**{n - w:+d}**")
        lines.append(_row([name, n, "?" if w is None else w, mark]))


def _units(lines: list[str], graph: Atsg) -> None:
    lines.append("## Units, in execution order")
    lines.append("")
    if not graph.units:
        lines.append("No unit was built.")
        return
    lines.extend(_header(["Unit", "Image", "Motion", "Main <- part", "Hand", "Origin"],
                         [False, True, False, False, False, False]))
    # A row per unit, so the cells are made here, not by _row: escaping is per character, so escaping
    # main and part apart is escaping "main <- part"; a unit id is a fresh text each row, escaped directly.
    esc = _Cells()
    origin = {o: _cell(o.value) for o in UnitOrigin}
    lines.extend(f"| {_cell(u.id)} | {esc[str(u.image)]} | {esc[u.motion]} | {esc[u.main]} <- {esc[u.part]} | "
                 f"{esc[u.hand]} | {origin[u.origin]} |" for u in graph.units)


def _details(lines: list[str], rows: Iterable[ImageStats]) -> None:
    lines.append("### Which parts, per image")
    lines.append("")
    shown = [r for r in rows if r.added_parts or r.removed_parts or r.count_added_parts or r.count_removed_parts]
    if not shown:
        lines.append("No image needed part information or a count correction.")
        return
    lines.extend(_header(["Image", "Name", "Part information added", "Part information removed",
                          "Count check added", "Count check removed"], [True, False, False, False, False, False]))
    lines.extend(_row([r.image, r.name, _parts(r.added_parts), _parts(r.removed_parts),
                       _parts(r.count_added_parts), _parts(r.count_removed_parts)]) for r in shown)


def _corrections(lines: list[str], graph: Atsg) -> None:
    lines.append("## Corrections")
    lines.append("")
    if graph.corrections:
        lines.extend(_header(["Kind", "Type", "Image", "Instance", "Reason"], [False, False, True, True, False]))
        lines.extend(_row([c.kind.value, c.type, c.image, c.instance, c.reason]) for c in graph.corrections)
    else:
        lines.append("The count check changed nothing.")
    lines.append("")
    lines.append("### Units the method placed itself (regrouped or count-added)")
    lines.append("")
    moved = [u for u in graph.units if u.origin is not UnitOrigin.DETECTED]
    if not moved:
        lines.append("None: every unit is where its image shows it.")
        return
    lines.extend(_header(["Unit", "Image", "Motion", "Main <- part", "Origin", "Provenance"],
                         [False, True, False, False, False, False]))
    lines.extend(_row([u.id, u.image, u.motion, f"{u.main} <- {u.part}", u.origin.value, u.provenance])
                 for u in moved)


def report(graph: Atsg, *, catalog: Catalog | None = None, picture: str | None = None) -> str:
    """Return the text of ``report.md`` for ``graph``.

    ``catalog``, when given, fills the final product's catalog column (the graph does not store the
    catalog's counts); ``picture``, when given, is the relative path of a drawing to show at the top.
    """
    lines = [f"# ATSG of {_cell(graph.product)}", ""]
    if graph.consistent:
        lines.append("**Consistent**: the manual converges to one product holding every catalog part "
                     "exactly its count.")
    else:
        lines.append("**Not consistent**: the manual does not converge to one product with the catalog's "
                     "counts; the warnings below say why.")
    lines.append("")
    lines.append(f"{len(graph.units)} units, {len(graph.nodes)} nodes, {len(graph.stats.images)} instruction "
                 f"images, {len(graph.corrections)} corrections, {len(graph.warnings)} warnings"
                 + (f"; detections below score {graph.min_score:g} dropped." if graph.min_score > 0 else "."))
    if picture is not None:
        lines.extend(["", f"![the ATSG of {_cell(graph.product)}]({picture})"])
    lines.append("")
    _final(lines, graph, catalog)
    lines.append("")
    _units(lines, graph)
    lines.extend(["", "## Table II: node configuration per image", ""])
    _figures(lines, graph, _TABLE2)
    lines.extend(["", "## Table III: complemented parts per image", ""])
    _figures(lines, graph, _TABLE3)
    lines.append("")
    _details(lines, graph.stats.images)
    lines.extend(["", "## Warnings", ""])
    if graph.warnings:
        lines.extend(f"- {_cell(w)}" for w in graph.warnings)
    else:
        lines.append("None.")
    lines.append("")
    _corrections(lines, graph)
    lines.append("")
    return "\n".join(lines)
