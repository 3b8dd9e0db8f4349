"""A BehaviorTree.CPP v4 XML tree of a plan, for ROS 2 users.

The tree runs one ``Sequence`` per arm under a ``Parallel`` node (all must succeed, any failure fails),
one action node per primitive, in the plan's order: ``ChangeTool``, ``Pick``, ``Move``, ``Motion``,
``Release`` and, with ``holding: arm``, ``Hold``. Where the arms must wait for each other, the tree says so
with two small nodes that an implementation backs with the blackboard: ``Signal key=...`` after a unit
whose output another arm needs (``done_<unit>``), ``WaitFor key=...`` before the unit that needs it. A
``Hold`` signals ``held_<unit>`` once it has the main assembly and lets go after ``done_<unit>``; the arm
joining the part waits for ``held_<unit>`` before it picks. ``TreeNodesModel`` declares every custom node
and its ports, so Groot2 can open the file.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from ..cell import seconds
from ..tasks import Problem
from ..timeline import Kind, Plan, Primitive

TREE = "AssemblyPlan"

# Custom action nodes and their input ports, as declared in TreeNodesModel.
PORTS: dict[str, tuple[str, ...]] = {
    "ChangeTool": ("arm", "tool", "duration"),
    "Pick": ("arm", "unit", "part", "instance", "tool", "duration"),
    "Move": ("arm", "unit", "part", "target", "tool", "duration"),
    "Motion": ("arm", "unit", "motion", "part", "target", "tool", "duration"),
    "Release": ("arm", "unit", "part", "tool", "duration"),
    "Hold": ("arm", "unit", "target", "tool", "until", "duration"),
    "Signal": ("key",),
    "WaitFor": ("key",),
}
_NODE = {Kind.CHANGE_TOOL: "ChangeTool", Kind.PICK: "Pick", Kind.MOVE: "Move", Kind.MOTION: "Motion",
         Kind.RELEASE: "Release", Kind.HOLD: "Hold"}


def _action(arm: str, p: Primitive) -> ET.Element:
    node = _NODE[p.kind]
    values = {"arm": arm, "unit": p.unit, "part": p.part, "instance": "" if p.part_instance is None else
              str(p.part_instance), "target": p.target, "tool": p.tool, "motion": p.motion,
              "until": f"done_{p.unit}", "duration": f"{seconds(p.end - p.start):g}"}
    return ET.Element(node, {k: values[k] for k in PORTS[node]})


def tree(prob: Problem, plan: Plan) -> ET.Element:
    """Return the ``<root>`` element of the plan's behavior tree."""
    tasks = {t.unit: t for t in prob.tasks}
    worker = {p.unit: lane.arm for lane in plan.lanes for p in lane.primitives if p.kind is Kind.PICK}
    holder = {p.unit: lane.arm for lane in plan.lanes for p in lane.primitives if p.kind is Kind.HOLD}
    # a unit signals when another arm waits on it: a successor elsewhere, or its holder
    signals: set[str] = set(holder)
    for t in prob.tasks:
        for q in t.preds:
            before = prob.tasks[q].unit
            if worker.get(before) != worker.get(t.unit) or (t.unit in holder and holder[t.unit] != worker.get(before)):
                signals.add(before)

    root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": TREE})
    bt = ET.SubElement(root, "BehaviorTree", {"ID": TREE})
    lanes = [lane for lane in plan.lanes if lane.primitives] or list(plan.lanes[:1])
    if len(lanes) > 1:
        top = ET.SubElement(bt, "Parallel", {"success_count": str(len(lanes)), "failure_count": "1"})
    else:
        top = bt
    for lane in lanes:
        seq = ET.SubElement(top, "Sequence", {"name": lane.arm})
        for p in lane.primitives:
            task = tasks.get(p.unit)
            if p.kind in (Kind.PICK, Kind.HOLD) and task is not None:
                mine = worker.get(p.unit) if p.kind is Kind.PICK else holder.get(p.unit)
                for q in task.preds:
                    before = prob.tasks[q].unit
                    if worker.get(before) != mine:
                        ET.SubElement(seq, "WaitFor", {"key": f"done_{before}"})
                if p.kind is Kind.PICK and p.unit in holder:
                    ET.SubElement(seq, "WaitFor", {"key": f"held_{p.unit}"})
            seq.append(_action(lane.arm, p))
            if p.kind is Kind.RELEASE and p.unit in signals:
                ET.SubElement(seq, "Signal", {"key": f"done_{p.unit}"})
        if not len(seq):
            ET.SubElement(seq, "AlwaysSuccess")
    model = ET.SubElement(root, "TreeNodesModel")
    for node, ports in PORTS.items():
        action = ET.SubElement(model, "Action", {"ID": node})
        for port in ports:
            ET.SubElement(action, "input_port", {"name": port})
    return root


def xml(prob: Problem, plan: Plan) -> str:
    """Return the plan's behavior tree as BehaviorTree.CPP v4 XML text."""
    root = tree(prob, plan)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
