"""``atsg plan``: atsg.json + a robot cell -> a timed, validated plan, its Gantt chart and exports, in one folder.

Writes ``plan.json``, ``gantt.png``, ``domain.pddl``, ``problem.pddl``, ``plan.pddl``, ``plan.bt.xml`` and
``plan.csv`` atomically. ``--validate PLAN.json`` checks a plan (say, one edited by hand) against the ATSG
and the cell instead of scheduling one, and with ``--out`` writes its exports; the ATSG defaults to the
``atsg.json`` beside the plan and the cell to the one the plan names. Exit codes: 0 a valid plan; 1 a plan
that breaks a constraint (the first one is named); 2 bad input, nothing written.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..errors import AtsgError, FileFormatError, InputError, PlanViolationError
from ..io import atsg_json
from ..io.files import read_json
from ..limits import GRAPH_BYTES
from ..plan.bundled import BUNDLED_CELLS
from ..plan.schedulers import SCHEDULERS
from .common import EXIT_INCONSISTENT, fail, handled, keep_until_exit

if TYPE_CHECKING:
    from ..plan import Plan

DEFAULT_CELL = "dual-arm"


def _given_plan(check: Path) -> Plan:
    from ..plan import plan_json

    try:
        return plan_json.load(read_json(check, cap=GRAPH_BYTES))
    except AtsgError as exc:
        raise exc.with_path(check) from None


def _plan_cell(check: Path, plan: Plan) -> str:
    """The cell a plan names, when it is a bundled one; else the plan cannot say which file it was."""
    if plan.cell in BUNDLED_CELLS or Path(plan.cell).is_file():
        return plan.cell
    raise InputError(f"the plan names cell {plan.cell!r}, which is no bundled cell ({', '.join(BUNDLED_CELLS)}): "
                     "give its file with --cell", check)


@handled
def plan(
    graph_path: Annotated[Path | None, typer.Argument(
        metavar="[ATSG_JSON]", help="An atsg.json written by 'atsg build' (with --validate: default, the "
                                    "atsg.json beside the plan).")] = None,
    cell: Annotated[str | None, typer.Option(
        "--cell", "-c", help=f"Cell YAML, or a bundled cell: {', '.join(BUNDLED_CELLS)} (default {DEFAULT_CELL}; "
                             "with --validate, the cell the plan names).")] = None,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Folder for plan.json, gantt.png, exports.")]
    = None,
    scheduler: Annotated[str, typer.Option("--scheduler", "-s", help=f"One of: {', '.join(SCHEDULERS)}.")]
    = "cpsat",
    time_limit: Annotated[float, typer.Option(min=0.1, help="The cpsat scheduler's budget, in deterministic "
                                              "seconds of work (the same plan under any load).")] = 10.0,
    workers: Annotated[int, typer.Option(min=1, help="Solver threads for cpsat.")] = 2,
    check: Annotated[Path | None, typer.Option(
        "--validate", metavar="PLAN_JSON", help="Validate this plan instead of scheduling one.")] = None,
) -> None:
    """Schedule an ATSG on a robot cell: a validated, timed plan for each arm, with Gantt chart and exports."""
    from ..pipeline.write import write_plan, write_report
    from ..plan import Options, problem, schedule
    from ..plan.cell import read_cell
    from ..plan.summary import summary
    from ..plan.validate import validate

    if scheduler not in SCHEDULERS:
        raise InputError(f"--scheduler: unknown scheduler {scheduler!r}; choose from {', '.join(SCHEDULERS)}")
    if out is None and check is None:
        raise InputError("--out: the folder to write the plan into is required (unless --validate)")
    given = _given_plan(check) if check is not None else None
    if graph_path is None:
        if check is None:
            raise InputError("ATSG_JSON: the atsg.json to plan is required (unless --validate)")
        graph_path = check.parent / "atsg.json"
    graph = atsg_json.read(graph_path)
    if not graph.units:  # the library plans it (an empty plan); a command asked to plan it was given the wrong file
        raise FileFormatError("the ATSG has no units: there is nothing to plan", graph_path)
    if cell is None:
        cell = DEFAULT_CELL if given is None or check is None else _plan_cell(check, given)
    the_cell, where = read_cell(cell)
    try:
        prob = problem(graph, the_cell)
    except FileFormatError as exc:
        raise exc.with_path(graph_path) from None
    except InputError as exc:
        raise exc.with_path(where) from None
    if given is not None:
        try:
            validate(prob, given)
        except PlanViolationError as exc:
            raise fail(f"{check}: {exc.message}", EXIT_INCONSISTENT) from None
        typer.echo(f"{check}: valid. {summary(given)}")
        if out is not None:
            written = write_plan(prob, given, out)
            typer.echo(f"wrote {', '.join(written)} to {out}")
        return
    try:
        result = schedule(prob, scheduler, Options(time_limit=time_limit, workers=workers))
    except PlanViolationError as exc:
        raise fail(f"{scheduler} scheduler broke a constraint: {exc.message}", EXIT_INCONSISTENT) from None
    assert out is not None
    written = write_plan(prob, result, out)
    keep_until_exit((graph, prob, result))
    typer.echo(summary(result))
    if result.metrics.status:
        typer.echo(f"{scheduler}: {result.metrics.status} ({result.metrics.solve_time:.2f} s)")
    typer.echo(f"wrote {', '.join(written)} to {out}")
    if (out / "report.html").exists() and (out / "atsg.json").exists():
        # The run's report is there already: show the plan in it too.
        typer.echo(f"updated {write_report(out)}")
