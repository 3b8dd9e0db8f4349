"""What every command shares: turning atsg's errors into one line and an exit code."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import ParamSpec, TypeVar

import typer

from ..errors import AtsgError
from ..gcpause import collector_paused

P = ParamSpec("P")
R = TypeVar("R")

EXIT_INCONSISTENT = 1
EXIT_BAD_INPUT = 2

# Set by the console script (atsg.cli.main), which ends the process without tearing down its heap:
# what a command leaves here is then never freed value by value (benchmarks/exit_cost.py measures what
# that saves). Left None under a test runner, where nothing is kept.
kept: list[object] | None = None


def keep_until_exit(value: object) -> None:
    """Let ``value`` live until the process ends, when it ends by the console script (see ``kept``)."""
    if kept is not None:
        kept.append(value)


def fail(message: str, code: int = EXIT_BAD_INPUT) -> typer.Exit:
    """Print ``message`` as one line on stderr and return the Exit to raise."""
    typer.echo(f"atsg: error: {message}", err=True)
    return typer.Exit(code)


def handled(fn: Callable[P, R]) -> Callable[P, R]:
    """Wrap a command so that an :class:`AtsgError` becomes one line on stderr and exit code 2.

    The command runs with the cyclic garbage collector paused (:mod:`atsg.gcpause`): a command is a public
    entry point, and the values it reads, builds and writes hold no reference cycle.
    """

    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        try:
            with collector_paused():
                return fn(*args, **kwargs)
        except AtsgError as exc:
            raise fail(str(exc).replace("\n", " ")) from None

    return wrapper
