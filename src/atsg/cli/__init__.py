"""The ``atsg`` command line: the only place that prints and exits.

Exit codes: 0 built and consistent; 1 built but not consistent (or a plan that fails validation);
2 bad input, with a one-line ``file: fault`` message on stderr and nothing written.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import typer

from . import build_cmd, eval_cmd, plan_cmd, report_cmd, run_cmd, synth_cmd, tables_cmd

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
    """Console-script entry point."""
    app()
