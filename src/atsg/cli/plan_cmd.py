"""``atsg plan``: atsg.json + a robot cell -> a timed, validated plan, its Gantt chart and exports, in one folder.

Writes ``plan.json``, ``gantt.png``, ``domain.pddl``, ``problem.pddl``, ``plan.pddl``, ``plan.bt.xml`` and
``plan.csv`` atomically. ``--validate PLAN.json`` checks a plan (say, one edited by hand) against the ATSG
and the cell instead of scheduling one, and with ``--out`` writes its exports. Exit codes: 0 a valid plan;
1 a plan that breaks a constraint (the first one is named); 2 bad input, nothing written.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..errors import AtsgError, FileFormatError, InputError, PlanViolationError
from ..io import atsg_json
from ..io.files import read_json, read_yaml, write_atomically
from .common import EXIT_INCONSISTENT, fail, handled, keep_until_exit

if TYPE_CHECKING:  # atsg.plan is imported by the functions that use it: other commands start faster
    from ..plan import Plan, Problem
    from ..plan.cell import Cell

BUNDLED = ("dual-arm", "single-arm")
# typer builds every command's help at start-up: the names of atsg.plan.SCHEDULERS, written out so
# that no other command imports atsg.plan (an unknown --scheduler is answered from the registry itself).
SCHEDULER_NAMES = "sequential, list, cpsat"


def read_cell_data(cell: str) -> tuple[object, str]:
    """Return the loaded YAML of the cell at path ``cell`` (or the bundled cell of that name) and where."""
    path = Path(cell)
    if not path.exists() and cell in BUNDLED:
        ref = resources.files("atsg.plan").joinpath("cells", f"{cell}.yaml")
        with resources.as_file(ref) as bundled:
            return read_yaml(bundled), f"{cell} (bundled)"
    return read_yaml(path), str(path)


def read_cell(cell: str) -> tuple[Cell, str]:
    """Return the cell at path ``cell``, or the bundled cell of that name, and where it was read from."""
    from ..plan.cell import parse_cell

    data, where = read_cell_data(cell)
    try:
        return parse_cell(data), where
    except AtsgError as exc:
        raise exc.with_path(where) from None


def write_plan(prob: Problem, plan: Plan, out: Path) -> list[str]:
    """Write plan.json, gantt.png and every export of ``plan`` into ``out`` atomically; return the names."""
    from ..plan import plan_json
    from ..plan.export import EXPORTERS
    from ..render.gantt import gantt

    contents: dict[str, str | bytes] = {"plan.json": plan_json.dumps(plan, prob), "gantt.png": gantt(plan)}
    for export in EXPORTERS.values():
        contents.update(export(prob, plan))
    return write_atomically(out, contents)


def summary(plan: Plan) -> str:
    from ..plan.cell import seconds

    m = plan.metrics
    changes = ", ".join(f"{lane.arm} {n}" for lane, n in zip(plan.lanes, m.tool_changes, strict=True))
    idle = ", ".join(f"{lane.arm} {seconds(t):g} s" for lane, t in zip(plan.lanes, m.idle, strict=True))
    proof = {True: "optimal", False: f"gap {m.gap:.1%}", None: "heuristic"}[m.optimal]
    return (f"{plan.product} on {plan.cell} ({plan.holding.value}), {plan.scheduler}: makespan "
            f"{seconds(m.makespan):g} s, lower bound {seconds(m.lower_bound):g} s (ratio {m.ratio:.3f}, {proof}); "
            f"tool changes: {changes}; idle: {idle}")


@handled
def plan(
    graph_path: Annotated[Path, typer.Argument(metavar="ATSG_JSON", help="An atsg.json written by 'atsg build'.")],
    cell: Annotated[str, typer.Option("--cell", "-c", help=f"Cell YAML, or a bundled cell: {', '.join(BUNDLED)}.")]
    = "dual-arm",
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Folder for plan.json, gantt.png, exports.")]
    = None,
    scheduler: Annotated[str, typer.Option("--scheduler", "-s", help=f"One of: {SCHEDULER_NAMES}.")]
    = "cpsat",
    time_limit: Annotated[float, typer.Option(min=0.1, help="Seconds the cpsat scheduler may search.")] = 10.0,
    workers: Annotated[int, typer.Option(min=1, help="Solver threads for cpsat.")] = 2,
    check: Annotated[Path | None, typer.Option(
        "--validate", metavar="PLAN_JSON", help="Validate this plan instead of scheduling one.")] = None,
) -> None:
    """Schedule an ATSG on a robot cell: a validated, timed plan for each arm, with Gantt chart and exports."""
    from ..plan import SCHEDULERS, Options, plan_json, problem, schedule
    from ..plan.validate import validate

    if scheduler not in SCHEDULERS:
        raise InputError(f"--scheduler: unknown scheduler {scheduler!r}; choose from {', '.join(SCHEDULERS)}")
    if out is None and check is None:
        raise InputError("--out: the folder to write the plan into is required (unless --validate)")
    graph = atsg_json.read(graph_path)
    the_cell, where = read_cell(cell)
    try:
        prob = problem(graph, the_cell)
    except FileFormatError as exc:
        raise exc.with_path(graph_path) from None
    except InputError as exc:
        raise exc.with_path(where) from None
    if check is not None:
        try:
            given = plan_json.load(read_json(check))
        except AtsgError as exc:
            raise exc.with_path(check) from None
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
        from .report_cmd import write_report

        typer.echo(f"updated {write_report(out)}")
