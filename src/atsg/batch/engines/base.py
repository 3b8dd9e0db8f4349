"""What an engine is handed: one task per manual to run, and where to report each outcome."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..job import Outcome, Runner, run_pipeline, run_source
from ..settings import Settings
from ..sources import Source


@dataclass(frozen=True, slots=True)
class Task:
    """Run ``source`` into ``root/<name>/`` with ``settings``; ``runner`` is the pipeline (a test may
    pass another module-level function)."""

    source: Source
    root: Path
    settings: Settings
    fingerprint: str
    runner: Runner = run_pipeline

    def __call__(self) -> Outcome:
        return run_source(self.source, self.root, self.settings, self.fingerprint, self.runner)


Done = Callable[[Outcome], None]
