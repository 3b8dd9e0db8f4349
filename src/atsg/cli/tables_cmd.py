"""``atsg tables``: print the paper's Tables II and III of a built ATSG."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..io import atsg_json
from .common import handled


@handled
def tables(
    path: Annotated[Path, typer.Argument(help="An atsg.json written by 'atsg build'.")],
) -> None:
    """Print the node configuration (Table II) and the complemented parts (Table III) per image."""
    from rich.console import Console

    from ..render.tables import print_tables

    print_tables(atsg_json.read(path), Console())
