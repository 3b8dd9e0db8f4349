"""``atsg sim``: a plan's folder -> its execution on simulated arms (MuJoCo), every motion planned, verified.

``atsg sim PLAN_DIR --out DIR`` reads ``PLAN_DIR/plan.json`` and ``PLAN_DIR/atsg.json``, the geometry
(``--geometry``, else ``PLAN_DIR/geometry.yaml``) and the cell (``--cell``, else the bundled cell the plan
names), plans every motion, runs them in physics, verifies the run and writes ``DIR/sim.json`` with copies
of every input (so that ``atsg sim --verify DIR`` re-checks it alone). Exit codes: 0 executed and
verified; 1 an arm cannot reach a part or its slot (what was done is written, naming the arm and the part)
or the verifier found a fault; 2 bad input (a geometry missing a type or slots, a plan for another cell
or ATSG, parts colliding in their own slots), nothing written.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
import yaml

from ..errors import AtsgError, FileFormatError, InputError, PlanViolationError
from ..io import atsg_json
from ..io import run_folder as rf
from ..io.files import read_json, read_text, read_yaml, write_atomically
from ..plan.cell import read_cell, read_cell_data
from .common import EXIT_INCONSISTENT, fail, handled, keep_until_exit

if TYPE_CHECKING:
    from ..sim.cellmodel import Prepared

PLANNER_NAMES = "rrtconnect"  # atsg.sim.motion.PLANNERS, written out: the help must not import OMPL


# What a finished run's sim.json holds, and the verifier reads.
_RUN_KEYS = ("times", "arms", "parts", "tools", "events", "executed", "assignment")


def _obj(path: Path) -> tuple[tuple[float, float, float], ...]:
    rows = [line.split() for line in read_text(path).splitlines()]
    try:
        return tuple((float(r[1]), float(r[2]), float(r[3])) for r in rows if r and r[0] == "v")
    except (IndexError, ValueError):
        raise InputError(f"{path}: not an OBJ mesh (a 'v' line without three numbers)") from None


def _geometry_files(path: Path) -> tuple[Any, dict[str, bytes]]:
    """Return the parsed geometry and its files (geometry.yaml and every mesh it names) for copying."""
    from ..sim.geometry import parse_geometry

    files: dict[str, bytes] = {"geometry.yaml": path.read_bytes() if path.exists() else b""}

    def mesh(name: str) -> tuple[tuple[float, float, float], ...]:
        where = path.parent / name
        if ".." in Path(name).parts or Path(name).is_absolute():
            raise InputError(f"{path}: mesh {name!r} must lie beside the geometry")
        files[name] = where.read_bytes() if where.exists() else b""
        return _obj(where)

    try:
        return parse_geometry(read_yaml(path), mesh), files
    except AtsgError as exc:
        raise exc.with_path(path) from None


def _prepare(graph_path: Path, plan_path: Path, geometry_path: Path, cell: str) -> tuple[
        Any, Any, Prepared, dict[str, bytes]]:
    # With the plan, as the run was prepared: where the assemblies stand depends on the arms it deals the
    # parts to (atsg.sim.orient), so the slots a re-check holds the parts to are the run's.
    from ..plan import plan_json, problem
    from ..plan.validate import validate
    from ..sim.cellmodel import prepare
    from ..sim.scene import parse_scene

    graph = atsg_json.read(graph_path)
    try:
        plan = plan_json.load(read_json(plan_path))
    except AtsgError as exc:
        raise exc.with_path(plan_path) from None
    the_cell, where = read_cell(cell or plan.cell)
    data, _ = read_cell_data(cell or plan.cell)
    try:
        validate(problem(graph, the_cell), plan)
    except PlanViolationError as exc:
        raise InputError(f"{plan_path}: not a plan of this ATSG on cell {the_cell.name!r}: {exc.message}") from None
    geometry, files = _geometry_files(geometry_path)
    if geometry.product != graph.product:
        raise InputError(f"{geometry_path}: the geometry is of {geometry.product!r}, the ATSG of {graph.product!r}")
    try:
        scene = parse_scene(the_cell, data.get("scene") if isinstance(data, dict) else None)
    except AtsgError as exc:
        raise exc.with_path(where) from None
    try:
        prep = prepare(graph, the_cell, scene, geometry, plan)
    except AtsgError as exc:
        raise exc.with_path(geometry_path) from None
    files["plan.json"] = plan_path.read_bytes()
    files["atsg.json"] = graph_path.read_bytes()
    files["cell.yaml"] = yaml.safe_dump(data, sort_keys=False).encode()
    return graph, plan, prep, files


def _pictures(prep: Prepared, value: dict[str, Any]) -> dict[str, bytes]:
    """Return sim.gif and sim.png, or nothing (with a warning) where MuJoCo cannot render off-screen."""
    from ..sim import render

    why = render.available()
    if why is not None:
        typer.echo(f"atsg: warning: no off-screen rendering here ({why}); simulated without the video", err=True)
        return {}
    images = render.frames(prep.xml, value)
    return {"sim.gif": render.gif(images), "sim.png": render.png(images[-1])}


def _summary(metrics: dict[str, Any]) -> str:
    return (f"{metrics['motions']} motions ({metrics['motions_first_try']} at the first try, median "
            f"{metrics['planning_time_median'] * 1000:.0f} ms); makespan {metrics['executed_makespan']:g} s "
            f"executed vs {metrics['scheduled_makespan']:g} s scheduled; pose error max "
            f"{metrics['max_position_error_mm']:.2f} mm, {metrics['max_angle_error_deg']:.2f} deg; physics "
            f"{metrics['physics_real_time_factor']:g}x real time; verified: {metrics['verified']}")


@handled
def sim(
    plan_dir: Annotated[Path | None, typer.Argument(metavar="PLAN_DIR", help="A folder with plan.json and atsg.json.")]
    = None,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Folder for sim.json and the run's inputs.")] = None,
    geometry: Annotated[Path | None, typer.Option(help="geometry.yaml (default: PLAN_DIR/geometry.yaml).")] = None,
    cell: Annotated[str, typer.Option("--cell", "-c", help="Cell YAML or bundled cell (default: the plan's).")]
    = "",
    planner: Annotated[str, typer.Option(help=f"Free-motion planner: {PLANNER_NAMES}.")] = "rrtconnect",
    check: Annotated[Path | None, typer.Option("--verify", metavar="DIR", help="Re-check a written run.")] = None,
    video: Annotated[bool, typer.Option(help="Render sim.gif and sim.png off-screen (MuJoCo, EGL).")] = True,
) -> None:
    """Execute a plan on simulated UR3e arms in MuJoCo: motions planned (OMPL RRT-Connect), run, verified."""
    os.environ.setdefault("MUJOCO_GL", "egl")  # off-screen rendering; read when mujoco is first imported
    from ..sim.execute import Runner, UnreachableError
    from ..sim.motion import PLANNERS
    from ..sim.physics import simulate
    from ..sim.sim_json import record, with_verdict
    from ..sim.verify import verify

    if check is not None:
        rec = rf.read_sim(check / rf.SIM)  # the run folder's reader: its schema checked, faults named
        if "error" in rec:
            raise fail(f"{check / rf.SIM}: the run stopped before its end ({rec['error']}): there is no "
                       "executed run to verify", EXIT_INCONSISTENT)
        if lack := [k for k in _RUN_KEYS if k not in rec]:
            raise FileFormatError(f"not a run written by atsg sim: no {', '.join(lack)}", check / rf.SIM)
        _, plan, prep, _ = _prepare(check / "atsg.json", check / "plan.json", check / "geometry.yaml",
                                    str(check / "cell.yaml"))
        verdict = verify(prep, plan, rec)
        if not verdict.ok:
            raise fail(f"{check}: {verdict.violations[0]}", EXIT_INCONSISTENT)
        typer.echo(f"{check}: verified ({verdict.states_checked} states; pose error max "
                   f"{verdict.max_position_error_mm:.2f} mm, {verdict.max_angle_error_deg:.2f} deg)")
        return
    if plan_dir is None or out is None:
        raise InputError("PLAN_DIR and --out are required (unless --verify DIR)")
    if planner not in PLANNERS:
        raise InputError(f"--planner: unknown planner {planner!r}; choose from {', '.join(PLANNERS)}")
    graph, plan, prep, files = _prepare(plan_dir / "atsg.json", plan_dir / "plan.json",
                                        geometry or plan_dir / "geometry.yaml", cell)
    started = time.perf_counter()
    runner = Runner(graph, plan, prep, planner)
    try:
        traj = runner.run()
    except UnreachableError as exc:
        partial = runner.partial()
        value = {"schema": "atsg-sim/1", "product": plan.product, "cell": plan.cell, "error": exc.message,
                 "executed": {a: list(v) for a, v in partial.executed.items()}, "motions": list(partial.motions),
                 "events": list(partial.events), "metrics": {"verified": False}}
        write_atomically(out, {**files, "sim.json": json.dumps(value, indent=1) + "\n"})
        raise fail(f"{exc.message} (what was done is in {out / 'sim.json'})", EXIT_INCONSISTENT) from None
    executed = simulate(prep, traj)
    value = record(prep, plan, traj, executed, planner)
    verdict = verify(prep, plan, json.loads(json.dumps(value)))
    value = with_verdict(value, verdict)
    value["metrics"]["wall_time"] = round(time.perf_counter() - started, 2)
    pictures = _pictures(prep, value) if video else {}
    written = write_atomically(out, {**files, **pictures, "sim.json": json.dumps(value) + "\n"})
    keep_until_exit((graph, prep, traj, executed))
    typer.echo(f"{plan.product} on {plan.cell}: {_summary(value['metrics'])}")
    typer.echo(f"wrote {len(written)} files to {out}")
    if not verdict.ok:
        raise fail(f"{out / 'sim.json'}: the verifier found: {verdict.violations[0]}", EXIT_INCONSISTENT)

