"""``atsg report DIR``: write ``DIR/report.html`` from ``DIR/atsg.json``, with ``DIR/plan.json`` and the
instruction images in ``DIR/images/`` when they are there.

Other commands that write into a run folder (``atsg plan``, ``atsg run``) call :func:`write_report`
after their own outputs, so the page always shows everything the folder holds.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated, Any

import typer

from ..errors import FileFormatError, InputError
from ..io import atsg_json
from ..io.files import AtomicDir, read_json
from ..io.guard import file_name
from ..io.inputs import read_bytes
from ..limits import GRAPH_BYTES, IMAGE_BYTES
from ..model import Atsg
from .common import handled

REPORT = "report.html"
_PICTURES = (".png", ".jpg", ".jpeg")


def _natural(p: Path) -> list[Any]:
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", p.name)]


def find_images(folder: Path, names: list[str]) -> dict[str, bytes]:
    """Return ``{image name: file bytes}`` for the instruction images in ``folder``.

    A file matches an image whose name is the file's name or its stem; when no name matches but the
    folder holds exactly one picture per image, they are paired in natural order (page-2 before page-10).
    Overlays (a name holding ``overlay``) are not instruction images and are left out.
    """
    if not folder.is_dir():
        return {}
    files = sorted((p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in _PICTURES
                    and "overlay" not in p.stem.lower()), key=_natural)
    by_key: dict[str, Path] = {}
    for p in files:
        by_key.setdefault(p.name, p)
        by_key.setdefault(p.stem, p)
    found = {n: by_key.get(n) or by_key.get(Path(n).stem) or by_key.get(_file_stem(n) or n) for n in names}
    pairs = {n: p for n, p in found.items() if p is not None}
    if not pairs and len(files) == len(names):
        pairs = dict(zip(names, files, strict=True))
    # The report is meant to be shared: a picture that links out of the run folder is not embedded.
    return {n: read_bytes(p, IMAGE_BYTES, folder.parent, "run folder's image") for n, p in pairs.items()}


def _file_stem(name: str) -> str | None:
    """Return the stem of the file ``atsg run`` writes image ``name`` to (see atsg.io.guard)."""
    try:
        return file_name(name)
    except InputError:
        return None


def read_run(folder: Path) -> tuple[Atsg, dict[str, Any] | None, dict[str, bytes], str]:
    """Return the ATSG of run folder ``folder``, its plan (or ``None``), its images, and why a plan that
    is there could not be used (``""`` when it could). A broken plan never stops the report."""
    graph = atsg_json.read(folder / "atsg.json")
    plan: dict[str, Any] | None = None
    problem = ""
    plan_path = folder / "plan.json"
    if plan_path.is_file():
        try:
            data = read_json(plan_path, cap=GRAPH_BYTES)
        except FileFormatError as exc:
            problem = str(exc)
        else:
            if isinstance(data, dict):
                plan = data
            else:
                problem = f"{plan_path}: not a plan (a JSON object was expected)"
    images = find_images(folder / "images", [im.name for im in graph.images])
    return graph, plan, images, problem


def write_report(folder: Path) -> Path:
    """Write ``folder/report.html`` atomically from what ``folder`` holds; return its path."""
    from ..report import render  # imported here: only commands that write the report pay for it

    graph, plan, images, problem = read_run(folder)
    page = render(graph, plan, images, plan_problem=problem)
    with AtomicDir(folder) as stage:
        (stage / REPORT).write_text(page, encoding="utf-8")
    return folder / REPORT


@handled
def report(
    folder: Annotated[Path, typer.Argument(help="A run folder holding atsg.json (and plan.json, images/).")],
) -> None:
    """Write DIR/report.html: one self-contained page with the graph, the images, the tables and the plan."""
    if folder.is_file() and folder.name == "atsg.json":
        folder = folder.parent
    if not folder.is_dir():
        raise FileFormatError("no such folder", folder)
    path = write_report(folder)
    typer.echo(str(path))
