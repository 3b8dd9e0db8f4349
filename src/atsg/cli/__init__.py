"""The ``atsg`` command line: the only place that prints and exits.

Exit codes: 0 built and consistent; 1 built but not consistent (or a plan that fails validation);
2 bad input, with a one-line ``file: fault`` message on stderr and nothing written.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

import typer

from . import build_cmd, common, eval_cmd, plan_cmd, report_cmd, run_cmd, synth_cmd, tables_cmd, train_cmd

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
    "train": train_cmd.train,
    "run": run_cmd.run,
    "build": build_cmd.build,
    "tables": tables_cmd.tables,
    "eval": eval_cmd.eval_run,
    "plan": plan_cmd.plan,
    "report": report_cmd.report,
}

for _name, _fn in COMMANDS.items():
    app.command(_name)(_fn)


def main() -> None:
    """Console-script entry point: run the command, then end the process at once.

    Ending it with ``os._exit`` skips freeing, one by one, the millions of values a large build leaves
    (the commands keep them: ``common.keep_until_exit``); every file is closed by then, and the
    standard streams are flushed here.
    """
    common.kept = []
    code: int | str | None = 0
    try:
        app()
    except SystemExit as exc:
        code = exc.code
    if isinstance(code, str):  # sys.exit("message"): the interpreter would print it and exit 1
        print(code, file=sys.stderr)
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code or 0)
