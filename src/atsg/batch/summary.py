"""The batch's own files: ``batch.json`` (every manual's outcome), ``batch.csv`` and ``index.html``.

The figures of a manual (images, detections, units, corrections, makespan) are read from the files its
run wrote, so that a skipped manual shows the same figures as when it ran.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from ..errors import AtsgError, FileFormatError
from ..io.files import read_json
from ..io.guard import write_file
from ..io.inputs import release
from .job import STATUSES, Outcome

SCHEMA = "atsg-batch/1"
BATCH_JSON, BATCH_CSV, INDEX_HTML = "batch.json", "batch.csv", "index.html"


@dataclass(frozen=True, slots=True)
class Row:
    """One manual's line of the summary: its outcome and the figures of what its run wrote."""

    name: str
    status: str
    exit_code: int | None
    reason: str
    seconds: float
    images: int | None
    detections: int | None
    units: int | None
    corrections: int | None
    makespan: float | None
    report: str | None
    fingerprint: str
    ended: str | None


def row(out: Path, o: Outcome) -> Row:
    """Return ``o``'s summary line, with the figures read from ``out/<name>/`` (None where absent)."""
    folder = out / o.name
    det = _json(folder / "detections.json")
    graph = _json(folder / "atsg.json")
    plan = _json(folder / "plan.json")
    images = detections = units = corrections = None
    makespan = None
    if det is not None:
        imgs = [i for i in det.get("images", []) if i.get("kind") != "parts"]
        images, detections = len(imgs), sum(len(i.get("detections", [])) for i in imgs)
    if graph is not None:
        units, corrections = len(graph.get("units", [])), len(graph.get("corrections", []))
    if plan is not None:
        makespan = plan.get("metrics", {}).get("makespan")
    report = f"{o.name}/report.html" if (folder / "report.html").is_file() else None
    return Row(o.name, o.status, o.exit_code, o.reason, o.seconds, images, detections, units, corrections,
               makespan, report, o.fingerprint, o.ended)


def _json(path: Path) -> Any:
    if not path.is_file():
        return None
    try:
        return read_json(path)
    except AtsgError:
        return None


def read_outcomes(out: Path) -> list[Outcome]:
    """Return the outcomes an earlier batch recorded in ``out/batch.json`` (none if there is no file).

    Raises :class:`FileFormatError` for a batch.json that is not ours or is damaged: resuming from a
    wrong record would skip manuals that were never run."""
    path = out / BATCH_JSON
    if not path.exists():
        return []
    data = read_json(path)
    release(path)  # the batch's own record, rewritten as manuals end: not an input the guard protects
    if not isinstance(data, dict) or data.get("schema") != SCHEMA or not isinstance(data.get("manuals"), list):
        raise FileFormatError(f"not a batch summary of schema {SCHEMA} (delete it, or use --force elsewhere)", path)
    keys = {f.name for f in fields(Outcome)}
    try:
        got = [Outcome(**{k: m[k] for k in keys if k in m or k != "ended"}) for m in data["manuals"]]
    except (KeyError, TypeError):
        raise FileFormatError("a manual's entry lacks a field of its outcome", path) from None
    if any(o.status not in STATUSES or o.ended not in (None, *STATUSES) for o in got):
        raise FileFormatError("a manual's status is not one of " + ", ".join(STATUSES), path)
    return got


def write_outcomes(out: Path, outcomes: list[Outcome]) -> None:
    """Write ``batch.json`` with ``outcomes`` (the record a resumed batch reads), as one file replaced at
    once: staging the whole folder (AtomicDir) would link in the manuals' folders being staged meanwhile."""
    write_file(out / BATCH_JSON, _document([asdict(o) for o in outcomes]))


def _document(manuals: list[dict[str, Any]]) -> str:
    return json.dumps({"schema": SCHEMA, "manuals": manuals}, indent=1) + "\n"


def write_all(out: Path, outcomes: tuple[Outcome, ...], rows: tuple[Row, ...]) -> None:
    """Write ``batch.json`` (outcomes and figures), ``batch.csv`` and ``index.html`` into ``out``."""
    from .index import index_html

    manuals = [asdict(r) for r in rows]
    buf = io.StringIO()
    cols = ["name", "status", "exit_code", "images", "detections", "units", "corrections", "makespan", "seconds",
            "reason"]
    writer = csv.DictWriter(buf, cols, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(manuals)
    for name, text in ((BATCH_JSON, _document(manuals)), (BATCH_CSV, buf.getvalue()),
                       (INDEX_HTML, index_html(out, rows))):
        write_file(out / name, text)
