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


@handled
def synth(
    product: Annotated[str, typer.Argument(
        help="The product description (YAML), or the name of a bundled one: "
             + ", ".join(p.stem for p in sorted(_PRODUCTS.glob("*.yaml"))) + ".")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write the manual and its ground truth.")],
    dpi: Annotated[int, typer.Option(min=50, max=600, help="Resolution of the pages.")] = 150,
    seed: Annotated[int, typer.Option(help="Picks the view angles, scales and jitter; same seed, same manual.")] = 0,
) -> None:
    """Draw a synthetic assembly manual (PDF, pages, catalog with templates, ground truth, 3D geometry)."""
    from ..sim.from_product import geometry_files
    from ..synth.manual import synthesize
    from ..synth.writer import read_product, write_manual

    prod = read_product(product)
    manual = synthesize(prod, seed=seed, dpi=dpi)
    geometry = {name: text.encode() for name, text in geometry_files(prod).items()}
    written = write_manual(manual, out, geometry)
    steps = sum(1 for im in manual.images if im.kind == "step")
    typer.echo(f"{manual.product}: {len(manual.pages)} pages, {steps} steps, {len(manual.units)} units; "
               f"wrote {len(written)} files to {out}")
