"""``atsg catalog``: a manual's PDF (or pages) in, a proposed catalog out, read from its own print.

Writes into ``--out`` (atomically): ``catalog.yaml`` (hardware from the inventory with its articles and
counts, tools supplied, body parts proposed from the steps; every guessed field marked),
``templates/`` (each item's crop, its labels cut away), ``reading.json`` (page kinds, steps and their
regions, inventory, callouts) and ``pages/`` (each page with what was read drawn on it).
Exit codes: 0 written; 1 written but some counts could not be read (guessed, marked, warned);
2 bad input (no inventory found, an unreadable PDF): one line, nothing written.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..errors import ManualError
from .common import EXIT_INCONSISTENT, handled

if TYPE_CHECKING:
    from rich.progress import Progress

    from ..ingest.model import InstructionImage
    from ..ingest.packed import PackedPages
    from ..model import Detection
    from ..read.model import ManualText
    from ..read.propose import Proposal

NO_INVENTORY = ("no inventory found (no page before the first printed step has count labels such as '4x'); "
                "atsg run --catalog takes a hand-made catalog instead")


Counter = Callable[[str, int], Callable[[], None]]  # (what, total) -> a tick per item done


def read_file(manual: Path, dpi: float, counter: Counter | None = None) -> tuple[PackedPages, ManualText]:
    """Return a manual's pages (RGB, kept compressed: a 300-page manual is never all in memory as pixels)
    and what they say; the PDF's text layer is used inside each page. ``counter`` makes the ticks of the
    progress bars (pages rendered, pages read)."""
    from ..ingest import open_manual
    from ..ingest.packed import PackedPages
    from ..ingest.pdftext import page_words
    from ..read.ocr import Recognizer
    from ..read.orient import quarter_turns
    from ..read.reader import read_manual

    pages = open_manual(manual, dpi)
    rendered = counter("pages rendered", len(pages)) if counter is not None else None
    rgb = PackedPages()
    for page in pages:  # one page's pixels at a time
        rgb.append(page.pixels)
        if rendered is not None:
            rendered()
    text = page_words(manual, dpi) if manual.suffix.lower() == ".pdf" else None
    recognizer = Recognizer()
    turns = quarter_turns(rgb.greys, dpi, recognizer)
    for i, k in enumerate(turns):
        if k:
            import numpy as np

            typer.echo(f"warning: page {i + 1} is turned a quarter; it is read turned back "
                       f"({90 * k} degrees counter-clockwise)", err=True)
            rgb[i] = np.ascontiguousarray(np.rot90(rgb[i], k))
            if text is not None:
                text[i] = []  # its text-layer boxes are in the page's own frame: the pixels are read instead
    done = counter("pages read", len(rgb)) if counter is not None else None
    return rgb, read_manual(rgb.greys, dpi, recognizer, text, done)


def propose_file(manual: Path, rgb: PackedPages, read: ManualText, product: str | None) -> Proposal:
    """Return the catalog proposed from a read manual; raise :class:`ManualError` if it has no inventory."""
    from ..read.blanking import blanks
    from ..read.bodies import propose_bodies
    from ..read.propose import propose

    if not read.items:
        raise ManualError(NO_INVENTORY, manual)
    greys = rgb.greys
    blanked = [blanks(p.containers, [c for c in read.callouts if c.page == p.number], greys[p.number - 1],
                      read.dpi)
               for p in read.pages]
    bodies = propose_bodies(read.steps, greys, [p.words for p in read.pages], blanked, read.dpi, read.callouts)
    name = product or re.sub(r"[^a-z0-9]+", "-", manual.stem.lower()).strip("-") or "product"
    return propose(read, greys, bodies, name)


def catalog_files(manual: Path, rgb: PackedPages, read: ManualText, proposal: Proposal) -> dict[str, bytes | str]:
    """Return the files ``atsg catalog`` writes, by path inside ``--out``."""
    from ..io.proposal import catalog_yaml, reading_json
    from ..pipeline import png
    from ..render.catalog_html import catalog_html
    from ..render.reading import reading_overlay

    files: dict[str, bytes | str] = {"catalog.yaml": catalog_yaml(proposal.catalog, manual.name),
                                     "reading.json": reading_json(read, str(manual))}
    for name, crop in proposal.templates.items():
        files[name] = png(crop, proposal.template_dpi.get(name))
    small = []
    for i, pixels in enumerate(rgb):
        drawn = reading_overlay(pixels, read, i + 1)
        files[f"pages/page-{i + 1:03d}.png"] = drawn
        small.append(_shrunk(drawn, HTML_PAGE_WIDTH))
    templates = {k: v for k, v in files.items() if k.startswith("templates/") and isinstance(v, bytes)}
    files["catalog.html"] = catalog_html(proposal.catalog, templates, small, manual.name)
    return files


HTML_PAGE_WIDTH = 620  # px of a page in catalog.html: 300 pages stay a file a browser opens


def _shrunk(png_bytes: bytes, width: int) -> tuple[bytes, float]:
    """Return a PNG scaled to ``width`` and the original pixels per new pixel."""
    import io

    from PIL import Image

    img = Image.open(io.BytesIO(png_bytes))
    scale = img.width / width
    buf = io.BytesIO()
    img.resize((width, max(1, round(img.height / scale))), Image.Resampling.LANCZOS).save(buf, format="PNG")
    return buf.getvalue(), scale


def summary(read: ManualText, proposal: Proposal) -> str:
    """Return the one-line account of what was read."""
    parts = proposal.catalog["parts"]
    assert isinstance(parts, dict)
    bodies = sum(1 for e in parts.values() if e["role"] == "body")
    tools = proposal.catalog.get("tools") or []
    assert isinstance(tools, list)
    return (f"{len(read.pages)} pages: {len(read.items)} inventory items ({len(parts) - bodies} hardware, "
            f"{len(tools)} tools), {len(read.steps)} printed steps, {len(read.callouts)} callouts, "
            f"{bodies} body parts proposed (guessed)")


@handled
def catalog(
    manual: Annotated[Path, typer.Argument(help="The manual: a PDF, a folder of page images, or a page image.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write catalog.yaml, templates/, reading.")],
    dpi: Annotated[float, typer.Option(min=72, max=600, help="Resolution the pages are read at.")] = 150.0,
    product: Annotated[str | None, typer.Option(help="The product's name (default: from the file name).")] = None,
    apply: Annotated[Path | None, typer.Option(
        "--apply", help="Apply a person's edits (saved by OUT/catalog.html) to OUT/catalog.yaml.")] = None,
) -> None:
    """Read a manual's inventory, steps and callouts from its print and propose its catalog."""
    if apply is not None:
        apply_file(manual, out, apply, dpi)
        return
    from rich.console import Console

    from ..io.files import AtomicDir, write_files
    from .run_cmd import _progress

    with _progress(Console(stderr=True)) as progress:
        rgb, read = read_file(manual, dpi, progress_counter(progress))
    proposal = propose_file(manual, rgb, read, product)
    files = catalog_files(manual, rgb, read, proposal)
    with AtomicDir(out) as stage:
        write_files(stage, files)
    typer.echo(f"{summary(read, proposal)}; wrote catalog.yaml, templates/, reading.json, pages/ to {out}")
    typer.echo(f"review {out / 'catalog.yaml'} (what was read is drawn on {out / 'pages'}/)")
    for note in proposal.notes:
        typer.echo(f"note: {note}", err=True)
    if proposal.unread_counts:
        typer.echo(f"warning: the count of {', '.join(proposal.unread_counts)} could not be read: written as 1, "
                   "marked guessed", err=True)
        raise typer.Exit(EXIT_INCONSISTENT)


class Reading:
    """What ``atsg run`` without ``--catalog`` read first: the proposed catalog, written to a temporary
    folder for the detector (its templates are files) and kept as files for ``OUT/catalog/``."""

    def __init__(self, manual: Path, rgb: PackedPages, read: ManualText, proposal: Proposal) -> None:
        import tempfile

        from ..io.files import write_files

        self.rgb, self.read = rgb, read
        self.files = catalog_files(manual, rgb, read, proposal)
        self._tmp = tempfile.TemporaryDirectory(prefix="atsg-catalog-")
        write_files(Path(self._tmp.name), self.files)
        self.catalog_path = Path(self._tmp.name) / "catalog.yaml"
        self._steps = {f"step-{s.number}": s for s in read.steps}
        parts = proposal.catalog["parts"]
        assert isinstance(parts, dict)
        self._fasteners = frozenset(n for n, e in parts.items() if e["role"] == "fastener")

    def images(self) -> list[InstructionImage]:
        from ..read.evidence import step_images

        return step_images(self.rgb, self.read)

    def printed(self, image: InstructionImage) -> tuple[int, int | None, int | None]:
        """Return how many times an instruction image's step is done (its "2x" mark), its printed step
        number and its page."""
        s = self._steps.get(image.name)
        return (s.repeat, s.number, s.page) if s is not None else (1, None, image.page)

    def with_callouts(self, images: list[InstructionImage], found: list[tuple[Detection, ...]],
                      types: frozenset[str]) -> list[tuple[Detection, ...]]:
        """Return each step image's detections with the hardware found along a drawn edge, or drawn too
        small, dropped (:mod:`atsg.read.edges`) and its callouts as evidence (:mod:`atsg.read.evidence`)."""
        from ..read.edges import along_lines
        from ..read.evidence import with_callouts

        out = []
        for im, f in zip(images, found, strict=True):
            s = self._steps.get(im.name)
            if s is not None:
                x1, y1, x2, y2 = s.region
                grey = self.rgb.greys[s.page - 1][y1:y2, x1:x2]
                f = with_callouts(s, along_lines(grey, f, self._fasteners, self.read.dpi), self.read.callouts, types)
            out.append(f)
        return out

    def close(self) -> None:
        self._tmp.cleanup()


def progress_counter(progress: Progress) -> Counter:
    """Return the :data:`Counter` of a rich progress display: one bar per thing counted."""
    def make(what: str, total: int) -> Callable[[], None]:
        task = progress.add_task(what, total=total)
        return lambda: progress.advance(task)
    return make


def read_catalog_first(manual: Path, dpi: float, count: Counter | None = None) -> Reading:
    """Return the catalog read from ``manual`` (see :class:`Reading`), as ``atsg catalog`` would write it."""
    rgb, read = read_file(manual, dpi, count)
    proposal = propose_file(manual, rgb, read, None)
    for note in proposal.notes:
        typer.echo(f"note: {note}", err=True)
    if proposal.unread_counts:
        typer.echo(f"warning: the count of {', '.join(proposal.unread_counts)} could not be read: written as 1, "
                   "marked guessed", err=True)
    return Reading(manual, rgb, read, proposal)


def apply_file(manual: Path, out: Path, edits_path: Path, dpi: float) -> None:
    """``atsg catalog MANUAL --out DIR --apply EDITS``: the edits applied to DIR/catalog.yaml, the added
    parts' templates cut from the manual's pages; DIR is rewritten atomically."""
    from ..catalog import parse_catalog
    from ..errors import AtsgError
    from ..ingest import open_manual
    from ..io.files import AtomicDir, read_yaml, write_files
    from ..io.inputs import release
    from ..io.proposal import catalog_yaml
    from ..pipeline import png
    from ..read.edits import apply_edits

    current = read_yaml(out / "catalog.yaml")
    release(out / "catalog.yaml")  # read to be rewritten with the edits: not an input the guard protects
    edits = read_yaml(edits_path)
    pages = open_manual(manual, dpi)
    try:
        final, crops = apply_edits(current, edits, len(pages))
        parse_catalog(final)
    except AtsgError as exc:
        raise exc.with_path(edits_path) from None
    files: dict[str, bytes | str] = {"catalog.yaml": catalog_yaml(final, manual.name)}
    for t in sorted((out / "templates").glob("*.png")) if (out / "templates").is_dir() else []:
        files[f"templates/{t.name}"] = t.read_bytes()
    wanted = {c.page for c in crops}
    for page in pages:
        if page.number in wanted:
            for c in crops:
                if c.page == page.number:
                    x1, y1, x2, y2 = (int(v) for v in c.box)
                    files[c.file] = png(page.pixels[max(0, y1):y2, max(0, x1):x2], page.dpi)
    with AtomicDir(out) as stage:
        write_files(stage, files)
    typer.echo(f"applied {edits_path}: {len(final['parts'])} part types, {len(crops)} added; "
               f"wrote {out / 'catalog.yaml'}")
