"""What a run is asked (:class:`RunOptions`), what it tells its caller as it works (:class:`Hooks`), and
what it made (:class:`RunResult`): the values that cross :func:`atsg.pipeline.run_manual`'s boundary."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING

from ..io import run_folder as rf
from ..model import Atsg, ImageKind, Manual

if TYPE_CHECKING:
    from ..decode import Decoded
    from ..plan import Plan


@dataclass(frozen=True, slots=True)
class RunOptions:
    """How to read, detect, build and plan; the defaults are ``atsg run``'s.

    ``detector`` names an entry of ``atsg.detect.DETECTORS`` (``model``, ``labels``, ``classes`` and
    ``threshold`` are its inputs); pages are rendered at ``dpi`` and split at white gutters of ``gutter``
    inches; ``parts_pages`` is ``auto``, ``none`` or page numbers ``1,2``; ``jobs`` detector processes;
    detections scoring below ``min_score`` are dropped before the method; ``render`` forces (True) or
    refuses (False) the drawings, else by size; ``cell`` is a cell file or a bundled cell's name, or None
    for no plan, scheduled by ``scheduler`` within ``time_limit`` seconds; ``decode`` chooses among the
    detector's candidates the consistent set of highest score (:mod:`atsg.decode`) before the method.
    """

    detector: str = "template"
    model: Path | None = None
    labels: Path | None = None
    classes: Path | None = None
    threshold: float | None = None
    dpi: float = 150.0
    gutter: float = 0.3
    parts_pages: str = "auto"
    jobs: int = 1
    min_score: float = 0.0
    render: bool | None = None
    cell: str | None = "dual-arm"
    scheduler: str = "cpsat"
    time_limit: float = 10.0
    decode: bool = True

    def record(self) -> tuple[tuple[str, rf.Scalar], ...]:
        """The options as run.json keeps them (paths as text)."""
        out: list[tuple[str, rf.Scalar]] = []
        for f in fields(self):
            v = getattr(self, f.name)
            out.append((f.name, str(v) if isinstance(v, Path) else v))
        return tuple(out)


def _no_counter(what: str, total: int | None) -> Callable[[], None]:
    return lambda: None


def _ignore(text: str) -> None:
    pass


def _ignore_stage(record: rf.StageRecord) -> None:
    pass


@dataclass(frozen=True, slots=True)
class Hooks:
    """What :func:`run_manual` tells its caller while it works (each does nothing by default):
    ``counter(what, total)`` returns the function to call as each page or image is done; ``warn(text)``
    hears each warning about the inputs as it is found; ``stage(record)`` each stage as it is written."""

    counter: Callable[[str, int | None], Callable[[], None]] = _no_counter
    warn: Callable[[str], None] = _ignore
    stage: Callable[[rf.StageRecord], None] = _ignore_stage


@dataclass(frozen=True, slots=True)
class RunResult:
    """What a run made: the manual as detected (``manual``: images with their detections and kinds), the
    ATSG, the plan (``None`` with no cell, or when the ATSG is not consistent), the warnings about the
    inputs (the ATSG's own are in ``graph.warnings``), the stages written in order, and whether the
    report was refreshed with the plan, and what decoding did."""

    out: Path
    manual: Manual
    graph: Atsg
    plan: Plan | None
    warnings: tuple[str, ...]
    stages: tuple[rf.StageRecord, ...]
    report: Path | None = None
    decoded: Decoded | None = None  # what decoding took and refused, when it ran

    @property
    def detections(self) -> int:
        return sum(len(im.detections) for im in self.manual.images)

    @property
    def parts_lists(self) -> int:
        return sum(im.kind is ImageKind.PARTS for im in self.manual.images)
