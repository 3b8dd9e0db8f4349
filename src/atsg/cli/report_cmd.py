"""``atsg report DIR``: write ``DIR/report.html`` from ``DIR/atsg.json``, with ``DIR/plan.json`` and the
instruction images in ``DIR/images/`` when they are there (:func:`atsg.pipeline.write.write_report`).

Other commands that write into a run folder (``atsg plan``, ``atsg run``) refresh the report after their
own outputs, so the page always shows everything the folder holds.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..errors import FileFormatError
from .common import handled


@handled
def report(
    folder: Annotated[Path, typer.Argument(help="A run folder holding atsg.json (and plan.json, images/).")],
) -> None:
    """Write DIR/report.html: one self-contained page with the graph, the images, the tables and the plan."""
    from ..pipeline.write import write_report

    if folder.is_file() and folder.name == "atsg.json":
        folder = folder.parent
    if not folder.is_dir():
        raise FileFormatError("no such folder", folder)
    path = write_report(folder)
    typer.echo(str(path))
