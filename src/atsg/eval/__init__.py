"""Measuring a run against the ground truth of a generated manual.

    truth.read_truth            ``truth.json`` (schema ``atsg-truth/1``), as ``atsg synth`` writes it
    detection.score_detections  precision and recall per part type at IoU 0.5
    units.compare_units         the ATSG's unit sequence against the true one, and its corrections

:func:`evaluate` reads a run folder (``images.json``, ``detections.json``, ``atsg.json``, as ``atsg run``
writes them) and returns both scores.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import FileFormatError
from ..io import atsg_json
from ..io.files import read_json
from ..model import Detection
from .detection import DetectionScore, RunImage, Tally, pair_images, score_detections
from .truth import Truth, read_truth
from .units import SequenceScore, UnitDiff, compare_units

__all__ = ["DetectionScore", "Evaluation", "RunImage", "SequenceScore", "Tally", "Truth", "UnitDiff", "evaluate",
           "read_run", "read_truth"]


@dataclass(frozen=True, slots=True)
class Evaluation:
    detection: DetectionScore
    units: SequenceScore
    step_map: tuple[tuple[int, int], ...]


def _detection(d: Any, where: str) -> Detection:
    if isinstance(d, str):
        return Detection(d)
    if not isinstance(d, dict) or not isinstance(d.get("label"), str):
        raise FileFormatError(f"{where}: not a detection")
    box = d.get("box")
    if box is not None and (not isinstance(box, list) or len(box) != 4):
        raise FileFormatError(f"{where}: a box needs 4 numbers")
    return Detection(d["label"], float(d.get("score", 1.0)),
                     None if box is None else (float(box[0]), float(box[1]), float(box[2]), float(box[3])))


def read_run(folder: Path) -> list[RunImage]:
    """Return the instruction images of a run folder with their detections and regions."""
    images = read_json(folder / "images.json")
    dets = read_json(folder / "detections.json")
    try:
        rows = images["images"]
        by_name = {im["image"]: im.get("detections", []) for im in dets["images"]}
        out = []
        for i, r in enumerate(rows):
            found = tuple(_detection(d, f"images.{i}") for d in by_name.get(r["image"], []))
            out.append(RunImage(r["image"], int(r["page"]), tuple(r["region"]), r["kind"], r.get("step"), found))
        return out
    except (KeyError, TypeError, ValueError) as exc:
        raise FileFormatError(f"not a run folder's images.json/detections.json: {exc}", folder) from None


def evaluate(folder: Path, truth: Truth) -> Evaluation:
    """Return the detection and ATSG scores of the run in ``folder`` against ``truth``."""
    run = read_run(folder)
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
