"""``atsg eval``: a run of ``atsg run`` measured against the ground truth of a generated manual.

Prints detection precision and recall per part type (IoU 0.5, assembly-step images), whether the
ATSG's unit sequence is exactly the true one, what differs unit by unit, and which corrections the
ATSG needed. Exit code 0 when the sequence is exact, 1 when it is not, 2 for bad input.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..errors import AtsgError
from ..io.guard import write_file
from .common import EXIT_INCONSISTENT, handled

if TYPE_CHECKING:  # the evaluation loads the detectors (numpy, OpenCV): only `atsg eval` imports it
    from rich.console import Console

    from ..eval import Evaluation


def as_json(ev: Evaluation) -> dict[str, Any]:
    """Return the evaluation as a JSON value (what ``--json`` writes)."""
    d, u = ev.detection, ev.units

    def tally(t: Any) -> dict[str, Any]:
        return {"label": t.label, "tp": t.tp, "fp": t.fp, "fn": t.fn, "precision": round(t.precision, 4),
                "recall": round(t.recall, 4)}

    return {
        "detection": {"iou": 0.5, "classes": [tally(c) for c in d.classes], "all": tally(d.total),
                      "by_origin": [tally(t) for t in d.by_origin],
                      "inset_hits": d.inset_hits, "unpaired_truth_images": list(d.unpaired_truth),
                      "unpaired_run_images": list(d.unpaired_run)},
        "atsg": {"exact": u.exact, "same_units_per_image": u.same_units, "consistent": u.consistent,
                 "units": len(u.ours), "true_units": len(u.truth), "differences": [str(x) for x in u.diffs],
                 "corrections": dict(u.corrections), "corrected": list(u.corrected)},
        "step_map": {str(a): b for a, b in ev.step_map},
    }


def print_evaluation(ev: Evaluation, console: Console) -> None:
    """Print the detection table and the ATSG comparison."""
    from rich.table import Table

    table = Table(title="Detection (assembly-step images, IoU 0.5)")
    for col in ("type", "TP", "FP", "FN", "precision", "recall"):
        table.add_column(col, justify="left" if col == "type" else "right")
    for t in (*ev.detection.classes, ev.detection.total):
        table.add_row(t.label, str(t.tp), str(t.fp), str(t.fn), f"{t.precision:.2f}", f"{t.recall:.2f}",
                      style="bold" if t.label == "all" else None)
    console.print(table)
    if any(t.label != "detector" for t in ev.detection.by_origin):
        # Callouts' evidence apart from what was drawn: recall is the share of true parts each found.
        by = Table(title="By origin (drawn detections, callouts' evidence)")
        for col in ("origin", "TP", "FP", "precision", "recall"):
            by.add_column(col, justify="left" if col == "origin" else "right")
        for t in ev.detection.by_origin:
            by.add_row(t.label, str(t.tp), str(t.fp), f"{t.precision:.2f}", f"{t.recall:.2f}")
        console.print(by)
    u = ev.units
    verdict = "[green]exact match[/]" if u.exact else (
        "[yellow]same units per image, other order[/]" if u.same_units else "[red]differs[/]")
    console.print(f"ATSG: {len(u.ours)} units vs {len(u.truth)} true: {verdict}"
                  f"{'' if u.consistent else ' (not consistent)'}")
    for diff in u.diffs:
        console.print(f"  {diff}")
    if u.corrections:
        console.print("corrections needed: " + ", ".join(f"{n} {k}" for k, n in u.corrections))
        for line in u.corrected:
            console.print(f"  {line}", highlight=False)
    else:
        console.print("corrections needed: none")


@handled
def eval_run(
    run_dir: Annotated[Path, typer.Argument(help="A folder written by 'atsg run'.")],
    truth: Annotated[Path, typer.Option("--truth", "-t", help="The manual's truth.json (from 'atsg synth').")],
    json_out: Annotated[Path | None, typer.Option("--json", help="Also write the figures to this JSON file.")] = None,
) -> None:
    """Measure a run against the truth: detection precision/recall, and the ATSG against the true units."""
    from rich.console import Console

    from ..eval import evaluate, read_truth

    gt = read_truth(truth)
    try:
        ev = evaluate(run_dir, gt)
    except AtsgError as exc:
        raise exc.with_path(truth) from None  # a fault without a file of its own: the truth does not fit
    print_evaluation(ev, Console())
    if json_out is not None:
        write_file(json_out, json.dumps(as_json(ev), indent=1) + "\n")
    if not ev.units.exact:
        raise typer.Exit(EXIT_INCONSISTENT)
