"""``atsg batch``: many manuals, each run as ``atsg run`` runs one, on local processes or on Ray."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from .common import EXIT_INCONSISTENT, handled

ENGINE_NAMES = ("local", "ray")  # atsg.batch.ENGINES, named here so that --help imports no engine


@handled
def batch(
    sources: Annotated[Path, typer.Argument(
        help="A folder whose sub-folders each hold a manual (manual.pdf or page images, catalog.yaml beside "
             "it), or a .yaml/.csv list of {name, manual, catalog, cell}.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write one run folder per manual into.")],
    engine: Annotated[str, typer.Option(help=f"Who runs the manuals: {', '.join(ENGINE_NAMES)}.")] = "local",
    jobs: Annotated[int, typer.Option(min=1, max=256, help="Manuals at once (local engine).")] = 1,
    address: Annotated[str | None, typer.Option(
        help="The Ray cluster (--engine ray): 'auto' or HOST:PORT; none starts a local Ray.")] = None,
    fan_out: Annotated[int | None, typer.Option(
        min=1, help="--engine ray: a manual with more instruction images detects each as a task of its own "
                    "(default 8).")] = None,
    timeout: Annotated[float, typer.Option(min=1.0, help="Stop a manual that runs longer, in seconds.")] = 1800.0,
    force: Annotated[bool, typer.Option("--force", help="Run manuals again even when unchanged and done.")] = False,
    detector: Annotated[str, typer.Option(help="As for atsg run.")] = "template",
    model: Annotated[Path | None, typer.Option(help="As for atsg run (--detector onnx).")] = None,
    dpi: Annotated[float, typer.Option(min=36, max=600, help="As for atsg run.")] = 150.0,
    cell: Annotated[str, typer.Option(help="The cell for manuals whose entry names none, or 'none'.")] = "dual-arm",
    decode: Annotated[bool, typer.Option("--decode/--no-decode", help="As for atsg run.")] = True,
) -> None:
    """Run every manual of SOURCES into OUT/<name>/; write batch.json, batch.csv and index.html.

    Exits 0 when every manual ended consistent (or was skipped as done), 1 when any did not (each one's
    reason is printed and recorded), 2 when the batch itself cannot start.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..batch import Outcome, Settings, check_out, read_sources, run_batch
    from ..errors import BatchError

    if engine not in ENGINE_NAMES:
        raise BatchError(f"--engine: unknown engine {engine!r}; choose from {', '.join(ENGINE_NAMES)}")
    found = read_sources(sources)
    check_out(out, found, sources)
    settings = Settings(detector=detector, model=model, dpi=dpi, cell=cell, decode=decode, timeout=timeout)
    counts = {"done": 0, "failed": 0, "skipped": 0}
    start = time.monotonic()
    console = Console(stderr=True)
    with Progress(TextColumn("manuals"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.description}"),
                  TimeElapsedColumn(), console=console, transient=True, disable=not console.is_terminal) as bar:
        task = bar.add_task("", total=len(found))

        def progress(o: Outcome) -> None:
            kind = "skipped" if o.status == "skipped" else "done" if o.status in ("consistent", "inconsistent") \
                else "failed"
            counts[kind] += 1
            ran = counts["done"] + counts["failed"]
            rate = ran / max(time.monotonic() - start, 1e-9) * 60
            bar.update(task, advance=1, description=f"{counts['done']} done, {counts['failed']} failed, "
                                                    f"{counts['skipped']} skipped, {rate:.1f}/min")

        result = run_batch(found, out, settings, engine=engine, jobs=jobs, address=address, fan_out=fan_out,
                           force=force,
                           progress=progress)
    by = {s: sum(o.status == s for o in result.outcomes) for s in dict.fromkeys(o.status for o in result.outcomes)}
    typer.echo(f"{len(result.outcomes)} manuals: " + ", ".join(f"{n} {s}" for s, n in by.items())
               + f"; wrote batch.json, batch.csv, index.html to {out}")
    for o in result.outcomes:
        if o.status in ("bad_input", "crashed", "timeout"):
            typer.echo(f"{o.name}: {o.status}: {o.reason}", err=True)
    if any(o.exit_code != 0 for o in result.outcomes):  # a skipped manual keeps the code it ended with
        raise typer.Exit(EXIT_INCONSISTENT)
