"""Reading a catalog file (YAML) into a validated :class:`~atsg.catalog.Catalog`."""

from __future__ import annotations

from pathlib import Path

from ..catalog import Catalog, parse_catalog
from ..errors import AtsgError
from .files import read_yaml


def read_catalog(path: str | Path) -> Catalog:
    """Read and validate the catalog at ``path``; every fault is raised naming ``path``."""
    data = read_yaml(path)
    try:
        return parse_catalog(data)
    except AtsgError as exc:
        raise exc.with_path(path) from None
