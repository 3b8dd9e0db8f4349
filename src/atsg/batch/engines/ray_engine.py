"""The Ray engine: each manual a Ray task, retried when the worker or node running it is lost.

The detector of each catalog is made once, by the driver, and put in the object store: every manual of
that catalog reads the same copy (a node fetches it once). A manual of more than ``FAN_OUT`` instruction
images detects each image as a task of its own, so that one long manual spreads over the cluster.

``address`` is passed to ``ray.init``: ``auto`` joins the cluster this machine belongs to, ``HOST:PORT``
a head node, and None starts a private local Ray. Every node writes its manuals' folders straight into
the batch's ``--out``, which must therefore be the same folder on every node (a shared file system).
At most one task per cluster CPU is in flight, so that a task's wait for a CPU does not count against
its timeout and a 10,000-manual batch does not put 10,000 tasks in the scheduler at once.
"""

from __future__ import annotations

import contextlib
import functools
import os
import socket
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from ...errors import AtsgError, BatchError
from ..job import CRASHED, TIMEOUT, Outcome, run_pipeline
from ..settings import Settings
from ..sources import Source
from .base import Done, Task

RETRIES = 3  # a task whose worker process or node dies is run again this many times
FAN_OUT = 8  # images: a manual with more detects them as tasks of their own (fewer: not worth a task each)
CONNECT_TIMEOUT = 30.0  # seconds to join the cluster before saying it does not answer
PROBE_TIMEOUT = 5.0  # seconds for HOST:PORT to accept a connection at all


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise BatchError("--engine ray needs Ray: pip install 'atsg[ray]'") from None
    return ray


def run(tasks: list[Task], done: Done, *, jobs: int, address: str | None, fan_out: int = FAN_OUT) -> None:
    """Run ``tasks`` as Ray tasks on the cluster at ``address``, calling ``done`` with each outcome."""
    ray = _ray()
    started_here = not ray.is_initialized()
    if started_here:
        _connect(ray, address)
    try:
        remote = ray.remote(num_cpus=1, max_retries=RETRIES, retry_exceptions=False)(_run_task)
        shared = _Shared(ray, fan_out)
        slots = max(1, int(ray.cluster_resources().get("CPU", 1)))  # --jobs is the local engine's
        pending = list(reversed(tasks))
        flying: dict[Any, tuple[Task, float]] = {}
        while pending or flying:
            while pending and len(flying) < slots:
                task = shared.runner_for(pending.pop())
                flying[remote.remote(task)] = (task, time.monotonic())
            deadline = min(start + t.settings.timeout for t, start in flying.values())
            ready, _ = ray.wait(list(flying), num_returns=1, timeout=max(0.0, deadline - time.monotonic()))
            now = time.monotonic()
            for ref in ready:
                task, start = flying.pop(ref)
                done(_outcome(ray, ref, task, now - start))
            for ref, (task, start) in list(flying.items()):
                if now - start >= task.settings.timeout:
                    ray.cancel(ref, force=True)
                    del flying[ref]
                    done(Outcome(task.source.name, TIMEOUT, None, f"stopped after {task.settings.timeout:g} s",
                                 round(now - start, 3), task.fingerprint))
    finally:
        if started_here:
            ray.shutdown()


def _run_task(task: Task) -> Outcome:
    return task()


class _Shared:
    """The detectors the driver made, one per catalog and settings, as object-store references."""

    def __init__(self, ray: Any, fan_out: int) -> None:
        self.ray, self.fan_out = ray, fan_out
        self.refs: dict[tuple[Path, Settings], Any] = {}

    def runner_for(self, task: Task) -> Task:
        """Return ``task`` running the pipeline with its catalog's shared detector (a task whose runner is
        not the pipeline, or whose detector cannot be made here, is left as it is: it fails in its run,
        where the failure is recorded as that manual's)."""
        if task.runner is not run_pipeline or task.source.catalog is None or task.source.labels is not None:
            return task  # (a manual's own label file makes a detector of its own)
        key = (task.source.catalog, task.settings)
        if key not in self.refs:
            try:
                self.refs[key] = self.ray.put(_make_detector(task.source.catalog, task.settings))
            except AtsgError:
                self.refs[key] = None
        ref = self.refs[key]
        return task if ref is None else replace(task, runner=functools.partial(run_shared, ref, self.fan_out))


def _make_detector(catalog: Path, settings: Settings) -> Any:
    from ...detect import DETECTORS, DetectorInput
    from ...io.catalog import read_catalog

    if settings.detector not in DETECTORS:
        raise BatchError(f"unknown detector {settings.detector!r}")
    return DETECTORS[settings.detector].create(
        DetectorInput(read_catalog(catalog), catalog, settings.model, settings.labels))


def run_shared(detector_ref: Any, fan_out: int, source: Source, out: Path, settings: Settings) -> int:
    """Run the pipeline in a Ray worker with the shared detector, fanning a long manual's images out."""
    import ray

    return run_pipeline(source, out, settings, detector=ray.get(detector_ref),
                        detect=functools.partial(_fan_out, fan_out))


def _fan_out(fan_out: int, detector: Any, images: Sequence[Any], done: Callable[[int], None]) -> list[Any]:
    from ...detect import detect_all

    if len(images) <= fan_out:
        return detect_all(detector, images, 1, done)
    import ray

    one = ray.remote(num_cpus=1, max_retries=RETRIES)(_detect_one)
    # The detector as the pipeline handed it over: its check() of these images may have set it up for
    # them (the labels detector matches label files to images), which the shared copy has not seen.
    mine = ray.put(detector)
    refs = [one.remote(mine, im) for im in images]
    out = []
    for i, ref in enumerate(refs):
        out.append(ray.get(ref))
        done(i)
    return out


def _detect_one(detector: Any, image: Any) -> Any:
    return detector(image)


def _connect(ray: Any, address: str | None) -> None:
    """``ray.init`` at ``address``, or raise one :class:`BatchError` line: a HOST:PORT is probed first,
    and the attempt is bounded, since Ray retries a silent address for long, printing as it goes."""
    import threading

    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "configure_logging": False}
    if address is None:
        # A private Ray, started from the main thread (started from another, it loses its GCS). "local":
        # a bare ray.init() would join a cluster already running on this machine instead.
        ray.init(address="local", **kwargs)
        return
    if address != "auto":
        _probe(address)
    failure: list[BaseException] = []

    def connect() -> None:
        try:
            ray.init(address=address, **kwargs)
        except Exception as exc:
            failure.append(exc)

    thread = threading.Thread(target=connect, daemon=True)
    with _quiet_stderr():
        thread.start()
        thread.join(CONNECT_TIMEOUT)
    if thread.is_alive():
        raise BatchError(f"--address {address}: no Ray cluster answered within {CONNECT_TIMEOUT:g} s")
    if failure:
        text = str(failure[0]).strip()
        raise BatchError(f"--address {address}: cannot reach a Ray cluster: "
                         f"{text.splitlines()[0] if text else type(failure[0]).__name__}")


def _probe(address: str) -> None:
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise BatchError(f"--address {address}: not 'auto' nor HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=PROBE_TIMEOUT).close()
    except OSError as exc:
        raise BatchError(f"--address {address}: no Ray cluster answers there ({exc.strerror or exc})") from None


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Silence file descriptor 2 while Ray connects: its C++ core logs every retry there itself."""
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def _outcome(ray: Any, ref: Any, task: Task, seconds: float) -> Outcome:
    try:
        got = ray.get(ref)
        if isinstance(got, Outcome):
            return got
        why = f"the task returned {type(got).__name__}, not an outcome"
    except Exception as exc:
        why = f"{type(exc).__name__} after {RETRIES} retries: {str(exc).strip().splitlines()[0][:300]}"
    return Outcome(task.source.name, CRASHED, None, why, round(seconds, 3), task.fingerprint)
