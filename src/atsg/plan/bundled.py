"""The robot cells shipped in the package (``--cell NAME``), by name: the folder is the registry.

Light on purpose: the CLI lists these names in its help at start-up.
"""

from __future__ import annotations

from pathlib import Path

BUNDLED_DIR = Path(__file__).resolve().parent / "cells"
BUNDLED_CELLS = tuple(sorted(p.stem for p in BUNDLED_DIR.glob("*.yaml")))
