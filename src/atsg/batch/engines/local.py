"""The local engine: each manual in a worker process of its own, ``jobs`` at a time.

A fresh process per manual (forked from a forkserver that has imported atsg once) is what isolates a
crash: a manual that segfaults, exhausts memory or runs past its timeout takes only its own process
with it. The parent waits on the workers' pipes and sentinels, so a dead worker is seen at once.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import os
import signal
import time
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess

from ..job import CRASHED, TIMEOUT, Outcome
from .base import Done, Task

_PR_SET_PDEATHSIG = 1  # prctl(2)
# Imported once by the forkserver, so that each manual's fresh process starts with them: every module a
# manual's run imports, lazy imports included (a test runs a manual in a fork and checks that it imports
# no atsg module more; importing them per manual cost ~1-3 s, more than a small manual's own work).
# Importing starts no thread, so the forks are safe; the forkserver itself never runs a detector.
PRELOAD = ["atsg.batch.job", "atsg.pipeline", "atsg.pipeline.write", "atsg.detect", "atsg.detect.labels",
           "atsg.detect.pool", "atsg.detect.template", "atsg.decode", "atsg.decode.floor", "atsg.decode.records",
           "atsg.ingest", "atsg.ingest.pagekinds", "atsg.plan", "atsg.plan.cell_schema", "atsg.plan.export",
           "atsg.plan.needs", "atsg.plan.plan_json", "atsg.plan.schedulers.cpsat", "atsg.report",
           "atsg.render.overlay", "atsg.render.graphviz", "atsg.render.gantt", "atsg.render.markdown",
           "atsg.render.tables", "numpy", "cv2", "PIL.Image", "PIL.JpegImagePlugin", "PIL.BmpImagePlugin",
           "PIL.GifImagePlugin", "PIL.PpmImagePlugin", "pypdfium2", "pygraphviz", "ortools.sat.python.cp_model",
           "concurrent.futures.process", "xml.etree.ElementTree", "importlib.resources.readers"]
_KILL_GRACE = 2.0  # seconds between asking a timed-out worker to stop and killing it


def _work(task: Task, conn: Connection) -> None:
    # Its own process group, so that a timed-out manual is stopped with any process it started.
    os.setpgid(0, 0)
    _die_with_parent()
    # A worker's own prints (warnings, progress) would garble the batch's progress bar.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    conn.send(task())
    conn.close()


def _die_with_parent() -> None:
    """End this worker when its parent, the forkserver, ends, as it does when the batch dies (Linux): an
    orphan would go on to swap its manual's folder in under a batch resumed meanwhile."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def run(tasks: list[Task], done: Done, *, jobs: int) -> None:
    """Run ``tasks``, at most ``jobs`` at once, calling ``done`` with each outcome as it ends."""
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(PRELOAD)
    pending = list(reversed(tasks))
    running: dict[int, tuple[Task, BaseProcess, Connection, float]] = {}
    proc: BaseProcess
    while pending or running:
        while pending and len(running) < jobs:
            task = pending.pop()
            recv, send = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_work, args=(task, send), daemon=True)
            proc.start()
            send.close()
            running[proc.sentinel] = (task, proc, recv, time.monotonic())
        deadline = min(start + t.settings.timeout for t, _, _, start in running.values())
        ready = wait([*running, *(c for _, _, c, _ in running.values())],
                     timeout=max(0.0, deadline - time.monotonic()))
        now = time.monotonic()
        for key, (task, proc, conn, start) in list(running.items()):
            outcome: Outcome | None = None
            if conn in ready or key in ready:
                outcome = _result(task, proc, conn, now - start)
            elif now - start >= task.settings.timeout:
                _stop(proc)
                outcome = Outcome(task.source.name, TIMEOUT, None, f"stopped after {task.settings.timeout:g} s",
                                  round(now - start, 3), task.fingerprint)
            if outcome is not None:
                proc.join()
                conn.close()
                del running[key]
                done(outcome)


def _result(task: Task, proc: BaseProcess, conn: Connection, seconds: float) -> Outcome:
    try:
        if conn.poll():
            got = conn.recv()
            if isinstance(got, Outcome):
                return got
    except (EOFError, OSError):
        pass
    proc.join()
    code = proc.exitcode
    why = (f"the worker was killed by {signal.Signals(-code).name}" if code is not None and code < 0
           else f"the worker exited with code {code} before reporting")
    return Outcome(task.source.name, CRASHED, None, why, round(seconds, 3), task.fingerprint)


def _stop(proc: BaseProcess) -> None:
    for sig in (signal.SIGTERM, signal.SIGKILL):
        if proc.pid is not None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, sig)
        proc.join(_KILL_GRACE)
        if not proc.is_alive():
            return
