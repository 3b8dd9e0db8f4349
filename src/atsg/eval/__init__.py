"""Measuring a run against the ground truth of a generated manual.

    truth.read_truth            ``truth.json`` (schema ``atsg-truth/1``), as ``atsg synth`` writes it
    detection.score_detections  precision and recall per part type at IoU 0.5
    units.compare_units         the ATSG's unit sequence against the true one, and its corrections

:func:`evaluate` reads a run folder (``images.json``, ``detections.json``, ``atsg.json``, as ``atsg run``
writes them, through :mod:`atsg.io.run_folder`) and returns both scores.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import FileFormatError
from ..io import atsg_json
from ..io.run_folder import read_images, read_run_detections
from .detection import DetectionScore, RunImage, Tally, pair_images, score_detections
from .truth import Truth, read_truth
from .units import SequenceScore, UnitDiff, compare_units

__all__ = ["DetectionScore", "Evaluation", "RunImage", "SequenceScore", "Tally", "Truth", "UnitDiff", "evaluate",
           "read_truth", "run_images"]


@dataclass(frozen=True, slots=True)
class Evaluation:
    detection: DetectionScore
    units: SequenceScore
    step_map: tuple[tuple[int, int], ...]


def run_images(folder: Path) -> list[RunImage]:
    """Return the images of a run folder (its images.json) with their detections (its detections.json)."""
    index = read_images(folder)
    manual = read_run_detections(folder)
    by_name = {im.name: im.detections for im in manual.images}
    return [RunImage(e.image, e.page, e.region, e.kind, e.step, by_name.get(e.image, ())) for e in index.images]


def evaluate(folder: Path, truth: Truth) -> Evaluation:
    """Return the detection and ATSG scores of the run in ``folder`` against ``truth``."""
    run = run_images(folder)
    graph = atsg_json.read(folder / "atsg.json")
    if truth.product and truth.product != graph.product:
        raise FileFormatError(f"this is the truth of {truth.product!r}, but the run built {graph.product!r}: "
                              "give the truth.json of the manual that was run")
    detection = score_detections(truth, run)
    truth_steps = {id(im): k for k, im in enumerate(truth.steps, start=1)}
    step_map: dict[int, int] = {}
    for i, j in pair_images(truth.images, run):
        t_step = truth_steps.get(id(truth.images[i]))
        r_step = run[j].step
        if t_step is not None and r_step is not None:
            step_map[r_step] = t_step
    units = compare_units(graph, truth.units, step_map)
    return Evaluation(detection, units, tuple(sorted(step_map.items())))
