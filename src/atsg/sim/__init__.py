"""Simulated dual-arm execution of a plan (``atsg sim``): the ``sim`` extra, MuJoCo and OMPL.

One module per stage: :mod:`.geometry` (geometry.yaml) and :mod:`.from_product` (what ``atsg synth``
writes) -> :mod:`.assign` (ATSG instances to slots) -> :mod:`.scene` (the cell's ``scene:``, stations and
trays) -> :mod:`.mjcf` (the MuJoCo model) and :mod:`.cellmodel` (all of it, checked) -> :mod:`.robot`
(UR3e kinematics, analytic IK) and :mod:`.world` (collision queries) -> :mod:`.motion` (RRT-Connect,
straight segments, timing) -> :mod:`.execute` (every primitive of the plan as timed joint paths, both arms
coordinated; over :mod:`.cellstate` (the cell at a time), :mod:`.coordinate` (free motions, waits and
re-plans) and :mod:`.grasp` (grasps and joins)) -> :mod:`.physics` (the run in MuJoCo) -> :mod:`.verify`
(the independent verifier) -> :mod:`.sim_json`, :mod:`.scene3d` and :mod:`.render` (sim.json with the
model for the report's 3D replay, the GIF and the still). Only the CLI touches files.
"""
