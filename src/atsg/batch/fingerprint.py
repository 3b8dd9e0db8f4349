"""A manual's fingerprint: one hash of every byte its run reads and of the settings it runs with.

A batch skips a manual whose output folder is complete and whose fingerprint is the one recorded when
that folder was written; any change to the manual, its catalog, a template, its cell, the settings or
atsg's version makes it run again.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from .. import __version__
from .settings import Settings
from .sources import Source

_CHUNK = 1 << 20


def fingerprint(source: Source, settings: Settings) -> str:
    """Return the hex SHA-256 of ``source``'s inputs (manual, catalog and its folder's templates, cell)
    and of ``settings``; files are taken by their path relative to their input and their bytes."""
    h = hashlib.sha256()
    h.update(json.dumps({"atsg": __version__, "settings": settings.identity(),
                         "cell": source.cell or settings.cell}, sort_keys=True).encode())
    _tree(h, "manual", source.manual)
    if source.catalog is not None:
        _tree(h, "catalog", source.catalog)
        templates = source.catalog.parent / "templates"
        if templates.is_dir():
            _tree(h, "templates", templates)
    cell = Path(source.cell or settings.cell)
    if cell.suffix in (".yaml", ".yml") and cell.is_file():
        _tree(h, "cell", cell)
    for extra in (settings.model, source.labels or settings.labels):
        if extra is not None and extra.exists():
            _tree(h, "extra", extra)
    return h.hexdigest()


def _tree(h: hashlib._Hash, role: str, path: Path) -> None:
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    for f in files:
        rel = f.name if f == path else f.relative_to(path).as_posix()
        h.update(f"\0{role}\0{rel}\0".encode())
        with f.open("rb") as fh:
            while chunk := fh.read(_CHUNK):
                h.update(chunk)
