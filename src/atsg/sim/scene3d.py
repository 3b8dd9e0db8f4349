"""The cell's MuJoCo model as plain data for a 3D viewer (the report's replay): bodies, geoms, sites, meshes.

Taken from the compiled model, so the viewer draws exactly what the physics ran: every body with its rest
pose in its parent (position, quaternion ``w x y z``) and its joint (a hinge: axis and point, in the body's
frame, named after the arm's joint; a free joint: a part, posed from its recorded track), every geom with
its shape in MuJoCo's convention (half sizes; capsules and cylinders along their z) and colour, the tool
centre points (sites), and each mesh as the vertices and triangles MuJoCo made of it (the convex hull of
the vertices the geometry gave). Floats are rounded to 0.01 mm and 1e-5: the data goes into a web page.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

_KINDS = {int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere", int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
          int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid", int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
          int(mujoco.mjtGeom.mjGEOM_BOX): "box", int(mujoco.mjtGeom.mjGEOM_MESH): "mesh"}


def _r(values: Any, digits: int = 5) -> list[float]:
    return [float(x) for x in np.round(np.asarray(values, dtype=float), digits).ravel()]


def describe(xml: str) -> dict[str, Any]:
    """Return the viewer's description of the model ``xml`` (MJCF text, :func:`atsg.sim.mjcf.build_mjcf`'s).

    ``bodies[i].parent`` indexes ``bodies`` (-1: the world); ``geoms[k].body`` and ``sites[k].body`` too.
    A body's ``joint`` is ``{name, axis, at}`` for a hinge, ``"free"`` for a part, absent when fixed.
    """
    model = mujoco.MjModel.from_xml_string(xml)

    def name(kind: mujoco.mjtObj, i: int) -> str:
        return mujoco.mj_id2name(model, kind, i) or ""

    bodies: list[dict[str, Any]] = []
    for b in range(1, model.nbody):
        body: dict[str, Any] = {"name": name(mujoco.mjtObj.mjOBJ_BODY, b), "parent": int(model.body_parentid[b]) - 1,
                                "pos": _r(model.body_pos[b]), "quat": _r(model.body_quat[b], 6)}
        if model.body_jntnum[b]:
            j = int(model.body_jntadr[b])
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                body["joint"] = "free"
            elif model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                body["joint"] = {"name": name(mujoco.mjtObj.mjOBJ_JOINT, j), "axis": _r(model.jnt_axis[j], 6),
                                 "at": _r(model.jnt_pos[j])}
        bodies.append(body)
    geoms = [{"name": name(mujoco.mjtObj.mjOBJ_GEOM, g), "body": int(model.geom_bodyid[g]) - 1,
              "kind": _KINDS[int(model.geom_type[g])], "size": _r(model.geom_size[g]), "pos": _r(model.geom_pos[g]),
              "quat": _r(model.geom_quat[g], 6), "rgba": _r(model.geom_rgba[g], 3),
              **({"mesh": int(model.geom_dataid[g])} if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH else {})}
             for g in range(model.ngeom) if int(model.geom_type[g]) in _KINDS]
    sites = [{"name": name(mujoco.mjtObj.mjOBJ_SITE, s), "body": int(model.site_bodyid[s]) - 1,
              "pos": _r(model.site_pos[s])} for s in range(model.nsite)]
    meshes = []
    for m in range(model.nmesh):
        v0, nv = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
        f0, nf = int(model.mesh_faceadr[m]), int(model.mesh_facenum[m])
        meshes.append({"vertices": _r(model.mesh_vert[v0:v0 + nv]),
                       "faces": [int(x) for x in model.mesh_face[f0:f0 + nf].ravel()]})
    return {"bodies": bodies, "geoms": geoms, "sites": sites, "meshes": meshes}
