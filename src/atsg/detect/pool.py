"""Running a detector over many instruction images, in this process or in ``jobs`` worker processes.

Workers are spawned (not forked: OpenCV's and onnxruntime's thread pools do not survive a fork) and
each gets its own copy of the detector, set to one thread where the detector allows it, so that
``--jobs N`` uses about N cores. Results come back in image order whatever order they finish in.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

import cv2

from ..errors import AtsgError, DetectorError
from ..ingest.model import InstructionImage
from ..model import Detection
from .base import Detector

Result = tuple[Detection, ...]
_worker: Detector | None = None


def _init(detector: Detector) -> None:
    global _worker
    cv2.setNumThreads(1)
    detector.single_threaded()
    _worker = detector


def _run(image: InstructionImage) -> tuple[Result, tuple[str, str, str | None] | None]:
    # An atsg error is sent back as plain values: the exception's own pickling would lose its path.
    assert _worker is not None
    try:
        return _worker(image), None
    except AtsgError as exc:
        return (), (type(exc).__name__, exc.message, exc.path)


def detect_all(detector: Detector, images: Sequence[InstructionImage], jobs: int = 1,
               done: Callable[[int], None] | None = None) -> list[Result]:
    """Return the detections of every image, in order; ``done(i)`` is called as image ``i`` finishes."""
    if jobs <= 1 or len(images) <= 1:
        out: list[Result] = []
        for i, im in enumerate(images):
            out.append(detector(im))
            if done is not None:
                done(i)
        return out
    results: list[Result | None] = [None] * len(images)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(jobs, len(images)), mp_context=ctx, initializer=_init,
                             initargs=(detector,)) as pool:
        futures = {pool.submit(_run, im): i for i, im in enumerate(images)}
        for fut in as_completed(futures):
            i = futures[fut]
            dets, err = fut.result()
            if err is not None:
                for f in futures:
                    f.cancel()
                raise DetectorError(f"{images[i].name}: {err[1]}", err[2])
            results[i] = dets
            if done is not None:
                done(i)
    return [r if r is not None else () for r in results]
