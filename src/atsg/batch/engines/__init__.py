"""Engines run a batch's manuals; each takes the same tasks and reports each manual's outcome as it ends.

    local   a pool of ``--jobs`` worker processes on this machine (the default; no extra dependency)
    ray     Ray tasks on a cluster (``atsg[ray]``; ``--address auto|HOST:PORT``, or a local Ray)

``ENGINES`` maps each name to its module's ``run``; the CLI's ``--engine`` choices come from it.
"""

from __future__ import annotations

from typing import Protocol

from .base import Done, Task


class Engine(Protocol):
    """Run every task, calling ``done`` with each outcome as it ends (in any order)."""

    def __call__(self, tasks: list[Task], done: Done, *, jobs: int, address: str | None,
                 fan_out: int | None) -> None: ...


def _local(tasks: list[Task], done: Done, *, jobs: int, address: str | None, fan_out: int | None) -> None:
    from . import local

    local.run(tasks, done, jobs=jobs)


def _ray(tasks: list[Task], done: Done, *, jobs: int, address: str | None, fan_out: int | None) -> None:
    from . import ray_engine

    ray_engine.run(tasks, done, jobs=jobs, address=address, fan_out=ray_engine.FAN_OUT if fan_out is None else fan_out)


ENGINES: dict[str, Engine] = {"local": _local, "ray": _ray}

__all__ = ["ENGINES", "Done", "Engine", "Task"]
