"""The paper's Table II (node configuration) and Table III (complemented parts) for the terminal.

Both come from ``graph.stats`` alone: one row per instruction image, then the "Entire ATSG" row. The
tables are drawn with ASCII rules so that their text is the same on every terminal and encoding
(the tests and the CLI tests compare it exactly); colour, when the console has it, is only style.
"""

from __future__ import annotations

from rich import box
from rich.console import Console
from rich.table import Table
from rich.text import Text

from ..model import Atsg, ImageStats, Totals

ENTIRE = "Entire ATSG"
TABLE2_TITLE = "Table II: node configuration per image"
TABLE3_TITLE = "Table III: complemented parts per image"


def _table(title: str, headers: tuple[str, ...], named: bool) -> Table:
    table = Table(title=title, box=box.ASCII2, title_style="bold", title_justify="left", header_style="bold")
    table.add_column("Image", justify="right", no_wrap=True)
    if named:
        table.add_column("Name", overflow="fold")
    for header in headers:
        table.add_column(header, justify="right", no_wrap=True)
    return table


def _rows(graph: Atsg, table: Table, figures: tuple[str, ...]) -> Table:
    """Fill ``table`` with the named ``Totals`` fields, image by image, then the entire row."""
    def cells(t: Totals) -> list[str | Text]:
        return [str(getattr(t, f)) for f in figures]

    named = len(table.columns) > len(figures) + 1
    rows: tuple[ImageStats, ...] = graph.stats.images
    for r in rows:
        # Text, not a str: an image name in brackets must not be read as rich markup.
        name = [Text(r.name)] if named else []
        table.add_row(str(r.image), *name, *cells(r.totals), end_section=r is rows[-1])
    table.add_row(Text(ENTIRE, style="bold"), *([""] if named else []), *cells(graph.stats.entire), style="bold")
    return table


def table2(graph: Atsg) -> Table:
    """Return Table II: the object, motion and hand nodes that touch each image's units, and the
    entire ATSG's distinct nodes."""
    return _rows(graph, _table(TABLE2_TITLE, ("Object nodes", "Motion nodes", "Hand nodes"), named=True),
                 ("object_nodes", "motion_nodes", "hand_nodes"))


def table3(graph: Atsg) -> Table:
    """Return Table III: per image, the part information added and removed (child parts carried over
    or detected again) and the parts the total-number check added or removed."""
    # Short enough for an 80-column terminal; Table II gives the image names.
    headers = ("Part info\nAdd", "Part info\nRemove", "Total number\nof each part\nAdd",
               "Total number\nof each part\nRemove")
    return _rows(graph, _table(TABLE3_TITLE, headers, named=False),
                 ("part_info_added", "part_info_removed", "count_added", "count_removed"))


def product_line(graph: Atsg) -> str:
    """Return one line saying whether the ATSG is consistent and what its final product holds."""
    verdict = "consistent" if graph.consistent else "NOT consistent (see the warnings)"
    if graph.final is None:
        return f"{graph.product}: {verdict}; no final product (no unit was built)"
    parts = ", ".join(f"{t} {n}" for t, n in graph.final.parts)
    return f"{graph.product}: {verdict}; final product {graph.final.main}: {parts}"


def print_tables(graph: Atsg, console: Console) -> None:
    """Print Table II, Table III, the product line and the warnings (one ``warning:`` line each)."""
    for table in (table2(graph), table3(graph)):
        # rich pads a table's title to the table's width; printed apart, no line ends in spaces.
        title, table.title = table.title, None
        console.print(Text(str(title), style="bold"), highlight=False, soft_wrap=True)
        console.print(table)
        console.print()
    console.print(Text(product_line(graph)), highlight=False, soft_wrap=True)
    for w in graph.warnings:
        console.print(Text(f"warning: {w}", style="yellow"), highlight=False, soft_wrap=True)
