"""The ``atsg`` command line: the only place that prints and exits.

Exit codes: 0 built and consistent; 1 built but not consistent (or a plan that fails validation);
2 bad input, with a one-line ``file: fault`` message on stderr and nothing written.
"""

from __future__ import annotations

import os
import sys
import threading
import traceback
from collections.abc import Callable
from typing import Annotated, Any

import typer

from . import (
    batch_cmd,
    build_cmd,
    catalog_cmd,
    common,
    eval_cmd,
    plan_cmd,
    report_cmd,
    run_cmd,
    sim_cmd,
    synth_cmd,
    tables_cmd,
    train_cmd,
)

app = typer.Typer(
    name="atsg",
    help="Assembly Task Sequence Graphs from graphical assembly instruction manuals.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

# Every subcommand, by name; a new stage registers its command here.
# Listed in pipeline order, which is also the order of `atsg --help`.
COMMANDS: dict[str, Callable[..., Any]] = {
    "synth": synth_cmd.synth,
    "catalog": catalog_cmd.catalog,
    "train": train_cmd.train,
    "run": run_cmd.run,
    "build": build_cmd.build,
    "tables": tables_cmd.tables,
    "eval": eval_cmd.eval_run,
    "plan": plan_cmd.plan,
    "report": report_cmd.report,
    "sim": sim_cmd.sim,
    "batch": batch_cmd.batch,
}

for _name, _fn in COMMANDS.items():
    app.command(_name)(_fn)


@app.callback()
def _options(debug: Annotated[bool, typer.Option(
        "--debug", help="On an internal error, print its traceback too.")] = False) -> None:
    """Assembly Task Sequence Graphs from graphical assembly instruction manuals."""
    common.debug = debug


def main() -> None:
    """Console-script entry point: run the command, then end the process at once.

    Ending it with ``os._exit`` skips the interpreter's teardown and the freeing, one by one, of the values
    a large command leaves (the commands keep them: ``common.keep_until_exit``); ``benchmarks/exit_cost.py``
    measures what that saves. Every file is closed by then, and the standard streams are flushed here. A
    command that left a thread running is not cut off: then the process ends as usual, joining it.
    """
    common.kept = []
    code: int | str | None = 0
    try:
        app()
    except SystemExit as exc:
        code = exc.code
    except Exception as exc:  # past every command's own handling (common.handled): still one line
        if common.debug:
            traceback.print_exc()
        print(f"atsg: error: internal error ({type(exc).__name__}: {common.one_line(str(exc))})", file=sys.stderr)
        code = common.EXIT_BAD_INPUT
    if isinstance(code, str):  # sys.exit("message"): the interpreter would print it and exit 1
        print(code, file=sys.stderr)
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    if any(t.is_alive() and not t.daemon for t in threading.enumerate() if t is not threading.main_thread()):
        sys.exit(code)
    os._exit(code or 0)
