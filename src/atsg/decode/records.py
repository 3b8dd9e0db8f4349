"""What decoding did, for a person: ``decode.json`` and the refused candidates' marks on the overlays."""

from __future__ import annotations

from typing import Any

from ..io.run_folder import DECODE_SCHEMA
from ..model import Detection
from . import Decoded, Verdict

SCHEMA = DECODE_SCHEMA


def decode_json(decoded: Decoded) -> dict[str, Any]:
    """Return ``decode.json``: per instruction image, every candidate with its verdict and reason."""
    images: dict[str, list[dict[str, Any]]] = {}
    steps: dict[str, int] = {}
    for v in decoded.verdicts:
        steps[v.image] = v.step
        images.setdefault(v.image, []).append({
            "label": v.label, "score": v.score, "box": list(v.box) if v.box is not None else None,
            "threshold": round(v.threshold, 4), "taken": v.taken, "reason": v.reason})
    return {"schema": SCHEMA, "taken": sum(v.taken for v in decoded.verdicts), "refused": len(decoded.refused),
            "rescued": len(decoded.rescued), "fallbacks": list(decoded.fallbacks),
            "repairs": list(decoded.repairs), "reverted": decoded.reverted,
            "images": [{"image": name, "step": steps[name], "candidates": cands} for name, cands in images.items()]}


def counts(decoded: Decoded) -> tuple[tuple[str, int | str], ...]:
    """Return what decoding did, for ``run.json``: candidates in all, taken, refused at or above their
    threshold, taken below it, images searched greedily, types taken again for pass 2, and why the
    detector's own choice was kept instead (empty when it was not)."""
    return (("candidates", len(decoded.verdicts)), ("taken", sum(v.taken for v in decoded.verdicts)),
            ("refused", len(decoded.refused)), ("taken_below_threshold", len(decoded.rescued)),
            ("greedy_images", len(decoded.fallbacks)), ("repairs", len(decoded.repairs)),
            ("reverted", decoded.reverted))


def refused_in(decoded: Decoded, image: str) -> tuple[tuple[Detection, ...], tuple[str, ...]]:
    """Return the candidates of ``image`` that decoding refused (at or above their threshold), as
    detections to draw, and a short note for each."""
    found: list[Verdict] = [v for v in decoded.refused if v.image == image]
    return (tuple(Detection(v.label, v.score, v.box) for v in found),
            tuple(v.reason.removeprefix("refused: ") for v in found))


def summary(decoded: Decoded) -> str:
    """Return one line: how many candidates were taken, refused and rescued, and any greedy fallback."""
    line = (f"decoding: took {sum(v.taken for v in decoded.verdicts)} of {len(decoded.verdicts)} candidates, "
            f"refused {len(decoded.refused)} above their threshold, took {len(decoded.rescued)} below it")
    if decoded.repairs:
        line += f"; went back for {len(decoded.repairs)} type(s) no image kept"
    if decoded.fallbacks:
        line += f"; greedy in {len(decoded.fallbacks)} image(s) (too many candidates to search exactly)"
    if decoded.reverted:
        line += "; kept the detector's own choice (decoding's built no consistent ATSG, the detector's did)"
    return line
