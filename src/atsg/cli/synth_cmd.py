"""``atsg synth``: a product description -> a generated line-art manual with its ground truth."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .common import handled

# typer builds every command's help at start-up, whatever the command: the bundled products are
# listed from their folder (atsg.synth.writer.PRODUCTS) rather than by importing atsg.synth, which
# loads numpy and Pillow.
_PRODUCTS = Path(__file__).resolve().parents[1] / "synth" / "products"
LAYOUT_NAMES = ("line", "ikea")  # the keys of atsg.synth.LAYOUTS (a test holds them equal), for the help


@handled
def synth(
    product: Annotated[str, typer.Argument(
        help="The product description (YAML), or the name of a bundled one: "
             + ", ".join(p.stem for p in sorted(_PRODUCTS.glob("*.yaml"))) + ".")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write the manual and its ground truth.")],
    dpi: Annotated[int, typer.Option(min=50, max=600, help="Resolution of the pages.")] = 150,
    seed: Annotated[int, typer.Option(help="Picks the view angles, scales and jitter; same seed, same manual.")] = 0,
    layout: Annotated[str, typer.Option(help="The page layout: line (a parts list, steps between white gutters) "
                                             "or ikea (cover, pictograms, hardware inventory with counts and "
                                             "article numbers, numbered steps with callouts and 2x marks).")] = "line",
    text_layer: Annotated[bool | None, typer.Option(
        "--text-layer/--no-text-layer",
        help="ikea layout: give the PDF an invisible text layer (default: the seed decides, one in three).")] = None,
) -> None:
    """Draw a synthetic assembly manual (PDF, pages, catalog with templates, ground truth, 3D geometry)."""
    from ..errors import InputError
    from ..sim.from_product import geometry_files
    from ..synth import LAYOUTS
    from ..synth.writer import read_product, write_manual

    if layout not in LAYOUTS:
        raise InputError(f"--layout: unknown layout {layout!r}; choose from {', '.join(LAYOUTS)}")
    if text_layer is not None and layout != "ikea":
        raise InputError("--text-layer: only the ikea layout has a text layer")
    prod = read_product(product)
    extra = {} if text_layer is None else {"text_layer": text_layer}
    manual = LAYOUTS[layout](prod, seed=seed, dpi=dpi, **extra)
    geometry = {name: text.encode() for name, text in geometry_files(prod).items()}
    written = write_manual(manual, out, geometry)
    steps = sum(1 for im in manual.images if im.kind == "step")
    typer.echo(f"{manual.product}: {len(manual.pages)} pages, {steps} steps, {len(manual.units)} units; "
               f"wrote {len(written)} files to {out}")
