"""One manual of a batch, run where an engine puts it: staged, then moved into ``OUT/<name>/`` whole.

The manual goes through the same library pipeline as ``atsg run``, into a staging folder under
``OUT/.staging/``; only when the run has ended (consistent, inconsistent, or stopped by bad input after
writing the stages it finished) is the staging folder swapped in for ``OUT/<name>/``. An interrupted or
crashed manual leaves its old folder (or none) as it was.
"""

from __future__ import annotations

import os
import shutil
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import AtsgError
from .settings import Settings
from .sources import Source

if TYPE_CHECKING:
    from ..detect.base import Detector
    from ..pipeline import DetectAll, RunOptions

STAGING = ".staging"

# The statuses a manual can end with, as batch.json names them.
CONSISTENT, INCONSISTENT, BAD_INPUT, CRASHED, TIMEOUT, SKIPPED = (
    "consistent", "inconsistent", "bad_input", "crashed", "timeout", "skipped")
STATUSES = (CONSISTENT, INCONSISTENT, BAD_INPUT, CRASHED, TIMEOUT, SKIPPED)


@dataclass(frozen=True, slots=True)
class Outcome:
    """How one manual ended: its status, the exit code ``atsg run`` would have given, a one-line reason
    when it did not end consistent, its wall time, and the fingerprint of its inputs and settings; a
    skipped manual keeps the exit code and reason of its last run, whose status is ``ended``."""

    name: str
    status: str
    exit_code: int | None
    reason: str
    seconds: float
    fingerprint: str
    ended: str | None = None  # for a skipped manual: the status its last run ended with

    @property
    def last_run(self) -> str:
        """The status the manual's last run ended with (its own, unless it was skipped this time)."""
        return self.ended if self.status == SKIPPED and self.ended else self.status


Runner = Callable[[Source, Path, Settings], int]


def run_pipeline(source: Source, out: Path, settings: Settings, *, detector: Detector | None = None,
                 detect: DetectAll | None = None) -> int:
    """Run ``source`` through :func:`atsg.pipeline.run_manual` into ``out``, as ``atsg run`` would;
    return its exit code (0 consistent, 1 not). Raises the pipeline's :class:`AtsgError` for bad input,
    after the stages it finished were written. ``detector`` and ``detect`` are run_manual's: an engine's
    shared detector and its way of running it."""
    from ..errors import BatchError
    from ..pipeline import run_manual

    if source.catalog is None:
        raise BatchError("no catalog.yaml beside the manual, and the list names none", source.manual)
    result = run_manual(source.manual, source.catalog, out, options(settings, source), detector=detector,
                        detect=detect)
    return 0 if result.graph.consistent else 1


def options(settings: Settings, source: Source) -> RunOptions:
    """Return the pipeline's options for ``source``: ``settings``, with the manual's own cell and label
    file where its entry gives them."""
    from ..pipeline import RunOptions

    cell = source.cell or settings.cell
    return RunOptions(detector=settings.detector, model=settings.model, labels=source.labels or settings.labels,
                      dpi=settings.dpi, cell=None if cell == "none" else cell, decode=settings.decode)


def run_source(source: Source, root: Path, settings: Settings, fingerprint: str,
               runner: Runner = run_pipeline) -> Outcome:
    """Run one manual into ``root/<name>/`` through its own staging folder; return how it ended.

    Bad input is an outcome (``bad_input``, with the error's line), not an exception; anything else
    that escapes the run is ``crashed`` with the exception's type and message: the batch goes on.
    """
    start = time.monotonic()
    stage = root / STAGING / f"{source.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}"
    stage.mkdir(parents=True)
    outcome = Outcome(source.name, CRASHED, None, "", 0.0, fingerprint)
    try:
        code = runner(source, stage / "out", settings)
        outcome = replace(outcome, status=CONSISTENT if code == 0 else INCONSISTENT, exit_code=code,
                          reason="" if code == 0 else "the ATSG is not consistent (see warnings in atsg.json)")
    except AtsgError as exc:
        outcome = replace(outcome, status=BAD_INPUT, exit_code=2, reason=str(exc).replace("\n", " "))
    except Exception as exc:
        outcome = replace(outcome, reason=f"{type(exc).__name__}: {exc}".replace("\n", " ")[:500])
    if outcome.status != CRASHED and (stage / "out").is_dir():
        swap_in(stage / "out", root / source.name)
    shutil.rmtree(stage, ignore_errors=True)
    return replace(outcome, seconds=round(time.monotonic() - start, 3))


def swap_in(new: Path, target: Path) -> None:
    """Put the folder ``new`` at ``target``, replacing what is there; each rename is atomic, and the old
    folder is moved aside before the new one takes its name, so ``target`` is never a mix of both."""
    old = target.with_name(f".{target.name}.old.{os.getpid()}")
    if target.exists():
        target.rename(old)
    new.rename(target)
    shutil.rmtree(old, ignore_errors=True)
