"""What a batch reads: the manuals to run, from a folder of manual folders or from a YAML/CSV list.

A folder: each sub-folder (sorted by name) holding ``manual.pdf``, or page images, is one manual named
after the sub-folder, with ``catalog.yaml`` beside it when there is one (as ``atsg synth`` writes them).
A list::

    - {name: chair, manual: chairs/chair.pdf, catalog: chairs/catalog.yaml, cell: single-arm}
    - {name: rack, manual: racks/rack-3/, labels: racks/rack-3.json}

(or a CSV file with the header ``name,manual,catalog,cell,labels``); paths are relative to the list's
folder. ``labels`` is the manual's own label file for ``--detector labels`` (detections someone already
has are per manual).
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import BatchError
from ..io.files import read_text, read_yaml

# Image files a folder manual may hold (ingest reads these; a folder of them is one manual).
PAGE_SUFFIXES = frozenset({".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp"})
# A manual's name becomes a folder name under --out: plain characters only, so that no name can reach
# outside it or collide with the batch's own files.
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
_RESERVED = frozenset({"batch.json", "batch.csv", "index.html"})
_KEYS = ("name", "manual", "catalog", "cell", "labels")


@dataclass(frozen=True, slots=True)
class Source:
    """One manual of a batch: its name (the output folder's), the manual, and its catalog, cell and label
    file where given."""

    name: str
    manual: Path
    catalog: Path | None = None
    cell: str | None = None
    labels: Path | None = None


def read_sources(path: Path) -> tuple[Source, ...]:
    """Return the manuals that ``path`` (a folder of manual folders, or a .yaml/.yml/.csv list) names.

    Raises :class:`BatchError` naming the file for a missing manual, a duplicate or unusable name, or an
    empty batch: a batch that would fail on its first manual is refused before any work is done.
    """
    if path.is_dir():
        sources = _from_folder(path)
    elif path.suffix.lower() in (".yaml", ".yml"):
        sources = _from_rows(_yaml_rows(path), path)
    elif path.suffix.lower() == ".csv":
        sources = _from_rows(_csv_rows(path), path)
    elif not path.exists():
        raise BatchError("no such file or folder", path)
    else:
        raise BatchError("not a folder of manuals, nor a .yaml or .csv list of them", path)
    if not sources:
        raise BatchError("names no manual (a folder needs sub-folders holding manual.pdf or page images)", path)
    seen: set[str] = set()
    for s in sources:
        if s.name in seen:
            raise BatchError(f"the name {s.name!r} is given to two manuals", path)
        seen.add(s.name)
    return tuple(sources)


def _from_folder(folder: Path) -> list[Source]:
    out = []
    for sub in sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith(".")):
        pdf = sub / "manual.pdf"
        if pdf.is_file():
            manual = pdf
        elif any(p.suffix.lower() in PAGE_SUFFIXES for p in sub.iterdir() if p.is_file()):
            manual = sub
        elif (sub / "pages").is_dir():
            manual = sub / "pages"
        else:
            continue
        catalog = sub / "catalog.yaml"
        out.append(Source(_name(sub.name, folder), manual, catalog if catalog.is_file() else None))
    return out


def _yaml_rows(path: Path) -> list[dict[str, object]]:
    data = read_yaml(path)
    if isinstance(data, dict) and set(data) == {"manuals"}:
        data = data["manuals"]
    if not isinstance(data, list) or not all(isinstance(r, dict) for r in data):
        raise BatchError("must be a list of {name, manual, catalog?, cell?} entries", path)
    return data


def _csv_rows(path: Path) -> list[dict[str, object]]:
    reader = csv.DictReader(io.StringIO(read_text(path)))
    if reader.fieldnames is None or "name" not in reader.fieldnames or "manual" not in reader.fieldnames:
        raise BatchError("needs a header line naming at least the columns name and manual", path)
    return [{k: v for k, v in row.items() if v not in (None, "")} for row in reader]


def _from_rows(rows: list[dict[str, object]], path: Path) -> list[Source]:
    base = path.parent
    out = []
    for i, row in enumerate(rows, start=1):
        unknown = sorted(set(map(str, row)) - set(_KEYS))
        if unknown:
            raise BatchError(f"entry {i}: unknown key {unknown[0]!r} (known: {', '.join(_KEYS)})", path)
        for key in ("name", "manual"):
            if not isinstance(row.get(key), str) or not row[key]:
                raise BatchError(f"entry {i}: {key!r} must be a non-empty string", path)
        for key in ("catalog", "cell", "labels"):
            if key in row and not isinstance(row[key], str):
                raise BatchError(f"entry {i}: {key!r} must be a string", path)
        manual = base / str(row["manual"])
        if not manual.exists():
            raise BatchError(f"entry {i} ({row['name']}): no such manual {str(row['manual'])!r}", path)
        catalog = base / str(row["catalog"]) if "catalog" in row else None
        if catalog is not None and not catalog.is_file():
            raise BatchError(f"entry {i} ({row['name']}): no such catalog {str(row['catalog'])!r}", path)
        labels = base / str(row["labels"]) if "labels" in row else None
        if labels is not None and not labels.exists():
            raise BatchError(f"entry {i} ({row['name']}): no such label file {str(row['labels'])!r}", path)
        cell = row.get("cell")
        out.append(Source(_name(str(row["name"]), path), manual, catalog, cell if isinstance(cell, str) else None,
                          labels))
    return out


def _name(name: str, where: Path) -> str:
    if not _NAME.fullmatch(name) or name in _RESERVED:
        raise BatchError(f"{name!r} cannot name an output folder (letters, digits, '.', '_', '-'; "
                         f"at most 100; not {', '.join(sorted(_RESERVED))})", where)
    return name
