"""What every command shares: turning atsg's errors into one line and an exit code."""

from __future__ import annotations

import functools
import re
import traceback
from collections.abc import Callable
from typing import ParamSpec, TypeVar

import click
import typer

from ..errors import AtsgError
from ..gcpause import collector_paused
from ..io.inputs import forget

P = ParamSpec("P")
R = TypeVar("R")

EXIT_INCONSISTENT = 1
EXIT_BAD_INPUT = 2

# Set by the console script (atsg.cli.main), which ends the process without tearing down its heap:
# what a command leaves here is then never freed value by value (benchmarks/exit_cost.py measures what
# that saves). Left None under a test runner, where nothing is kept.
kept: list[object] | None = None
debug = False  # atsg --debug: print the traceback of an internal error
# A staging folder's name (AtomicDir: ".out.k3j2x9/"), left out of a message about one of its files.
_STAGE = re.compile(r"/\.[^/]+\.[a-z0-9_]{8}(?=/)")


def keep_until_exit(value: object) -> None:
    """Let ``value`` live until the process ends, when it ends by the console script (see ``kept``)."""
    if kept is not None:
        kept.append(value)


def fail(message: str, code: int = EXIT_BAD_INPUT) -> typer.Exit:
    """Print ``message`` as one line on stderr and return the Exit to raise."""
    typer.echo(f"atsg: error: {message}", err=True)
    return typer.Exit(code)


def handled(fn: Callable[P, R]) -> Callable[P, R]:
    """Wrap a command so that any fault becomes one line on stderr and exit code 2: an
    :class:`AtsgError` as it is worded, an ``OSError`` (a full disk, a read-only folder) as
    ``file: what the system said``, anything else as an internal error (the traceback with ``--debug``).

    The command runs with the cyclic garbage collector paused (:mod:`atsg.gcpause`): a command is a public
    entry point, and the values it reads, builds and writes hold no reference cycle.
    """

    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        forget()  # a new command: no input read yet (the writers' guard protects what it reads)
        try:
            with collector_paused():
                return fn(*args, **kwargs)
        except AtsgError as exc:
            raise fail(str(exc).replace("\n", " ")) from None
        except (typer.Exit, typer.Abort, click.exceptions.ClickException, KeyboardInterrupt):
            raise
        except OSError as exc:
            raise fail(os_fault(exc)) from None
        except MemoryError:
            raise fail("out of memory: the input is too large for this machine") from None
        except RecursionError:
            raise fail("an input is nested too deeply to be read") from None
        except Exception as exc:  # the last resort: one line, not a traceback
            if debug:
                traceback.print_exc()
            raise fail(f"internal error ({type(exc).__name__}: {one_line(str(exc))}); "
                       "run 'atsg --debug ...' for the traceback") from None

    return wrapper


def one_line(text: str, width: int = 300) -> str:
    """Return ``text`` on one line, cut to ``width`` characters."""
    flat = " ".join(text.split())
    return flat if len(flat) <= width else flat[:width - 3] + "..."


def os_fault(exc: OSError) -> str:
    """Return ``file: fault`` for an operating-system error, naming the output rather than its stage."""
    name = exc.filename if exc.filename is not None else exc.filename2
    reason = exc.strerror or one_line(str(exc))
    where = _STAGE.sub("", str(name)) if name is not None else None
    return f"{where}: {reason}" if where else reason
