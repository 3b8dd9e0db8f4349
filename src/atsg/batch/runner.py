"""A batch: every manual of the sources run by an engine, those already done skipped, all recorded.

``batch.json`` is rewritten (atomically) after every manual that ends, so that an interrupted batch
knows, when run again, which manuals are done: a manual is skipped when its folder holds a complete
run and ``batch.json`` records the same fingerprint for it.
"""

from __future__ import annotations

import contextlib
import fcntl
import shutil
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import BatchError
from ..io import guard
from . import summary
from .engines import ENGINES
from .engines.base import Task
from .fingerprint import fingerprint
from .job import BAD_INPUT, CONSISTENT, INCONSISTENT, SKIPPED, STAGING, Outcome, Runner, run_pipeline
from .settings import Settings
from .sources import Source

# A manual's run is complete when its folder holds these: atsg run wrote its ATSG (a bad-input stop
# writes earlier stages only, and such a manual is run again).
COMPLETE = ("detections.json", "atsg.json")
LOCK = ".lock"


@dataclass(frozen=True, slots=True)
class BatchResult:
    """Every manual's outcome, in the sources' order, and the figures read from its folder."""

    outcomes: tuple[Outcome, ...]
    rows: tuple[summary.Row, ...]


def check_out(out: Path, sources: tuple[Source, ...], listing: Path) -> None:
    """Raise :class:`BatchError` if ``out`` is or holds one of the inputs, or lies inside the sources
    folder or a manual's folder: a batch never writes among the manuals it reads."""
    o = out.resolve()
    for p in (listing, *(s.manual for s in sources), *(s.catalog for s in sources if s.catalog)):
        r = p.resolve()
        if r == o or r.is_relative_to(o):
            raise BatchError(f"--out {out} holds the input {p}: choose a folder apart from the inputs")
    for folder in (p for p in (listing, *(s.manual for s in sources)) if p.is_dir()):
        if o.is_relative_to(folder.resolve()):
            raise BatchError(f"--out {out} lies inside the input folder {folder}: choose a folder outside it")


def run_batch(sources: tuple[Source, ...], out: Path, settings: Settings, *, engine: str = "local",
              jobs: int = 1, address: str | None = None, fan_out: int | None = None, force: bool = False,
              runner: Runner = run_pipeline, progress: Callable[[Outcome], None] | None = None) -> BatchResult:
    """Run every manual of ``sources`` into ``out/<name>/`` on ``engine``; return every outcome.

    Skips (status ``skipped``) a manual whose recorded fingerprint matches and whose folder is complete,
    unless ``force``. ``jobs`` manuals run at once locally (on Ray: at most one per cluster CPU);
    ``fan_out`` (Ray) is the most instruction images a manual detects in its own task. Writes
    ``batch.json``, ``batch.csv`` and ``index.html`` into ``out``.
    """
    if engine not in ENGINES:
        raise BatchError(f"--engine: unknown engine {engine!r}; choose from {', '.join(ENGINES)}")
    guard.claim_folder(out)  # an --out of somebody else's files is refused, as for every writer
    out.mkdir(parents=True, exist_ok=True)
    if not (out / guard.MARKER).exists():
        (out / guard.MARKER).write_text(guard.MARKER_TEXT, encoding="utf-8")
    with _locked(out):
        return _run(sources, out, settings, engine, jobs, address, fan_out, force, runner, progress)


def _run(sources: tuple[Source, ...], out: Path, settings: Settings, engine: str, jobs: int,
         address: str | None, fan_out: int | None, force: bool, runner: Runner,
         progress: Callable[[Outcome], None] | None) -> BatchResult:
    clean_staging(out)
    known = {o.name: o for o in summary.read_outcomes(out)}
    outcomes: dict[str, Outcome] = {}
    tasks = []
    for s in sources:
        fp = fingerprint(s, settings)
        old = known.get(s.name)
        if not force and old is not None and old.fingerprint == fp and _done(old, out / s.name):
            outcomes[s.name] = replace(old, status=SKIPPED, ended=old.last_run, seconds=0.0)
            if progress:
                progress(outcomes[s.name])
        else:
            tasks.append(Task(s, out, settings, fp, runner))
    # Keep what an earlier run recorded of manuals still to run, until they end again.
    order = [s.name for s in sources]

    def done(o: Outcome) -> None:
        outcomes[o.name] = o
        summary.write_outcomes(out, [outcomes.get(n) or known[n] for n in order if n in outcomes or n in known])
        if progress:
            progress(o)

    try:
        ENGINES[engine](tasks, done, jobs=jobs, address=address, fan_out=fan_out)
    finally:
        clean_staging(out)
    final = tuple(outcomes[n] for n in order)
    rows = tuple(summary.row(out, o) for o in final)
    summary.write_all(out, final, rows)
    return BatchResult(final, rows)


def _done(old: Outcome, folder: Path) -> bool:
    """Whether ``old``'s run need not be done again with the same inputs: it built its ATSG and the folder
    still holds it, or it was bad input (the same bytes give the same fault). A crash or a timeout may
    not come again, so those manuals run again."""
    if old.last_run == BAD_INPUT:
        return True
    return old.last_run in (CONSISTENT, INCONSISTENT) and all((folder / f).is_file() for f in COMPLETE)


@contextlib.contextmanager
def _locked(out: Path) -> Iterator[None]:
    """Hold ``out/.lock`` for the batch: two batches writing one folder would undo each other's work."""
    with (out / LOCK).open("w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise BatchError("another batch is writing into this folder", out) from None
        yield


def clean_staging(out: Path) -> None:
    """Remove what dead runs left in ``out``: the staging folder and folders moved aside for a swap.

    Called with the batch's lock held and no manual running, when all of it is stale."""
    shutil.rmtree(out / STAGING, ignore_errors=True)
    for old in out.glob(".*.old.*"):
        shutil.rmtree(old, ignore_errors=True)
