"""A simulated run (``sim.json``, :mod:`atsg.sim.sim_json`) as the report's 3D replay data: compact and plain.

The page replays what the physics recorded, not what was planned: each arm's executed joint angles and
each part's track, so a part follows the gripper because it did in MuJoCo, and stays at its slot once
joined because it did. The recording (every 20 ms) is thinned to ``fps`` samples a second, joint angles
rounded to 1e-4 rad (0.05 mm at the UR3e's reach) and positions to 0.01 mm; a part's track keeps the
sample before each pause, so the page may interpolate linearly between the samples it has.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import FileFormatError

FPS = 25.0


def _thin(times: Sequence[float], step: float) -> list[int]:
    """Return the indexes of ``times`` kept: the first, the last, each at least ``step`` after the last kept,
    and each followed by a gap of more than ``step`` (where a track pauses)."""
    keep: list[int] = []
    for k, t in enumerate(times):
        if not keep or k == len(times) - 1 or t - times[keep[-1]] >= step - 1e-9 or times[k + 1] - t > step + 1e-9:
            keep.append(k)
    return keep


def _round(row: Sequence[float], digits: int) -> list[float]:
    return [round(float(x), digits) for x in row]


def replay_data(sim: Mapping[str, Any], fps: float = FPS) -> dict[str, Any]:
    """Return the replay's data from sim.json's value ``sim``: the scene, each arm's joints on one time grid
    (``q[arm]``: six angles per time, flat), each part's track (eight numbers per sample, flat: t, position,
    quaternion w x y z) and final pose, the tools mounted, each arm's executed primitives (start, end, kind,
    unit, part instance, scheduled start and end) and the metrics.

    Raises :class:`FileFormatError` when ``sim`` is not a finished run with its scene (an unreachable part
    stops a run before physics; sim.json of an older atsg has no scene).
    """
    if "error" in sim:
        raise FileFormatError(f"the simulated run stopped: {sim['error']}")
    if not isinstance(sim.get("scene"), dict):
        raise FileFormatError("sim.json holds no scene (written by an older atsg sim: run it again)")
    try:
        times = [float(t) for t in sim["times"]]
        step = 1.0 / fps
        keep = _thin(times, step) if times else []
        arms = {a["arm"]: a["q"] for a in sim["arms"]}
        parts = {}
        for p in sim["parts"]:
            track = p["track"]
            kept = _thin([float(r[0]) for r in track], step)
            parts[p["slot"]] = {"type": p["type"], "instance": p["instance"], "final": _round(p["final"], 5),
                                "track": [x for k in kept for x in _round(track[k], 5)]}
        executed = {arm: [[round(float(e["start"]), 3), round(float(e["end"]), 3), e["kind"], e["unit"],
                           e["part_instance"], *(round(float(x), 3) for x in e["scheduled"])] for e in rows]
                    for arm, rows in sim["executed"].items()}
        return {
            "times": [round(times[k], 3) for k in keep],
            "q": {arm: [x for k in keep for x in _round(q[k], 4)] for arm, q in arms.items()},
            "parts": parts,
            "tools": sim["tools"],
            "executed": executed,
            "events": [[round(float(e["t"]), 3), e["event"], e["slot"]] for e in sim["events"]],
            "metrics": sim["metrics"],
            "scene": sim["scene"],
        }
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        raise FileFormatError(f"not a sim.json this report can replay: {type(exc).__name__}: {exc}") from None
