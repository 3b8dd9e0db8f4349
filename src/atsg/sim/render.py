"""The executed run as pictures: off-screen frames rendered by MuJoCo (EGL), an animated GIF and a still.

The recorded states (joint angles, part tracks, tool timeline) are posed in the cell's model and drawn
from one camera over the table. :func:`available` says whether an off-screen OpenGL context can be made
here (``MUJOCO_GL=egl`` with Debian's ``libegl1`` and ``libegl-mesa0``); without one the caller simulates,
skips the pictures and warns.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

import mujoco
import numpy as np
from PIL import Image

WIDTH, HEIGHT = 400, 300
FRAMES = 100  # at most: a README-sized animation


def available() -> str | None:
    """Return None when MuJoCo can render off-screen here, else why not (one line)."""
    try:
        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='0.1'/></worldbody></mujoco>")
        with mujoco.Renderer(model, 16, 16) as r:
            r.update_scene(mujoco.MjData(model))
            r.render()
    except Exception as exc:  # the GL back end raises whatever its library raises
        return f"{type(exc).__name__}: {exc}".splitlines()[0]
    return None


def _camera() -> mujoco.MjvCamera:
    cam = mujoco.MjvCamera()
    cam.lookat[:] = (0.25, 0.0, 0.14)
    cam.distance = 0.85
    cam.azimuth = 150.0
    cam.elevation = -30.0
    return cam


def frames(xml: str, value: Mapping[str, Any], fps: float = 8.0, most: int = FRAMES) -> list[Image.Image]:
    """Return at most ``most`` frames of a run (``value``: sim.json's), evenly spaced over it, the last
    one at its end (the finished product)."""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    times = np.array(value["times"], dtype=float)
    arms = {a["arm"]: np.array(a["q"], dtype=float) for a in value["arms"]}
    qadr = {a: [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{a}/j{j + 1}")]
                for j in range(6)] for a in arms}
    padr = {p["slot"]: model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"part/{p['slot']}")]
            for p in value["parts"]}
    tracks = {p["slot"]: p["track"] for p in value["parts"]}
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(model.ngeom)]
    out: list[Image.Image] = []
    cam = _camera()
    with mujoco.Renderer(model, HEIGHT, WIDTH) as renderer:
        for t in np.linspace(0.0, float(times[-1]), most):
            k = min(int(np.searchsorted(times, t)), len(times) - 1)
            for a, q in arms.items():
                data.qpos[qadr[a]] = q[k]
            for sid, track in tracks.items():
                row = _row(track, t)
                data.qpos[padr[sid]:padr[sid] + 7] = row[1:8]
            for a, timeline in value["tools"].items():
                tool = next((x for t0, x in reversed(timeline) if t0 <= t), timeline[0][1])
                for g, n in enumerate(names):
                    if n.startswith(f"{a}/tool/"):
                        model.geom_rgba[g, 3] = 1.0 if n.split("/")[2] == tool else 0.0
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=cam)
            out.append(Image.fromarray(renderer.render()))
    return out


def _row(track: Sequence[Sequence[float]], t: float) -> Sequence[float]:
    row = track[0]
    for r in track:
        if r[0] > t:
            break
        row = r
    return row


def gif(images: Sequence[Image.Image], fps: float = 10.0) -> bytes:
    """Return an animated GIF of ``images`` (a shared palette keeps it small)."""
    buf = io.BytesIO()
    pal = [im.convert("P", palette=Image.Palette.ADAPTIVE, colors=96) for im in images]
    pal[0].save(buf, format="GIF", save_all=True, append_images=pal[1:], duration=int(1000 / fps), loop=0,
                optimize=True)
    return buf.getvalue()


def png(image: Image.Image) -> bytes:
    buf = io.BytesIO()
    image.save(buf, format="PNG", optimize=True)
    return buf.getvalue()

