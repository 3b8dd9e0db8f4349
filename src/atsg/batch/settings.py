"""The settings every manual of a batch runs with; they are part of each manual's fingerprint."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True, slots=True)
class Settings:
    """How each manual is run (as ``atsg run``'s options of the same names), and how long it may take.

    ``cell`` is the default cell for entries that name none; ``timeout`` (seconds) stops a manual that
    runs longer and records it as ``timeout``.
    """

    detector: str = "template"
    model: Path | None = None
    labels: Path | None = None
    dpi: float = 150.0
    cell: str = "dual-arm"
    decode: bool = True
    timeout: float = 1800.0

    def identity(self) -> dict[str, Any]:
        """Return the settings that change a manual's outputs, as JSON values (the timeout does not)."""
        values = asdict(self)
        del values["timeout"]
        return {k: None if v is None else str(v) if isinstance(v, Path) else v for k, v in values.items()}
