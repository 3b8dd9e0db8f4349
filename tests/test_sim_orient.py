"""atsg sim: an assembly turned at its station where no arm would reach a slot of it, and identical parts
dealt to slots the arm that picks them reaches (pure kinematics, no physics)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

pytest.importorskip("mujoco")

from atsg.plan.cell import parse_cell
from atsg.sim.assign import Assignment, by_arm, matching
from atsg.sim.geometry import parse_geometry
from atsg.sim.orient import Turn, choose_turns, score, turned
from atsg.sim.scene import parse_scene, station_poses

from .test_sim import geometry_data

ROOT = Path(__file__).resolve().parents[1]


def _dual() -> Any:
    raw = yaml.safe_load((ROOT / "cells" / "dual-arm.yaml").read_text())
    return parse_scene(parse_cell(raw), raw["scene"])


def test_an_assembly_whose_screw_no_arm_drives_is_turned_until_one_does() -> None:
    # a screw driven along +x... from +x into the plate's edge, low on the dual-arm cell's first station: the
    # right arm would reach across its own base, the left one beyond its reach; a quarter turn makes the
    # screw's axis cross the line between the bases
    data = geometry_data()
    data["parts"]["plate"] = [{"box": [0.03, 0.06, 0.005], "pos": [0, 0, 0.005]}]
    data["slots"][2].update({"pos": [0.03, 0.0, 0.012], "quat": [0.7071068, 0, 0.7071068, 0], "axis": [1, 0, 0]})
    data["mates"] = []
    geo, scene = parse_geometry(data, lambda name: ()), _dual()
    stations = station_poses(geo, scene)
    driven = frozenset({"screw"})
    assert score(geo, scene, stations, "plate.0", driven)[0] == 1
    turns = choose_turns(geo, scene, stations, driven)
    assert turns["plate.0"].yaw != 0.0
    at = turned(geo, stations, turns)
    assert score(geo, scene, at, "plate.0", driven)[0] == 0
    # the turn is about the footprint's centre, which stays over the station
    before, after = stations["plate.0"][:2, 3], at["plate.0"][:2, 3]
    assert float(np.linalg.norm(before - after)) < 0.01
    # held as it is, a screw every arm reaches is not turned
    assert choose_turns(geo, scene, at, driven) == {"plate.0": Turn()}


def test_identical_parts_go_to_slots_their_arm_reaches() -> None:
    # two screws of one image: the left arm's is nearer slot a, which only the right arm reaches, so it
    # takes slot b (the nearest its arm does reach) and the right arm's takes a
    data = geometry_data()
    data["slots"].append({"id": "screw.1", "type": "screw", "pos": [-0.018, 0.018, 0.01], "axis": [0, 0, 1],
                          "parent": "plate.0"})
    geo = parse_geometry(data, lambda name: ())
    targets = {"screw.0": np.eye(4), "screw.1": np.eye(4)}
    targets["screw.1"][0, 3] = 0.3
    left, right = np.zeros(3), np.array([0.5, 0.0, 0.0])
    assignment = Assignment({2: "screw.0", 3: "screw.1"}, ())
    arm = {2: "left", 3: "right"}
    reach = {("left", "screw.1"), ("right", "screw.0"), ("right", "screw.1")}
    got = by_arm(assignment, geo, {2: left, 3: right}, targets, [2, 3], {2: 1, 3: 1},
                 lambda inst, sid: (arm[inst], sid) in reach)
    assert got.slots == {2: "screw.1", 3: "screw.0"}
    # without the reach, each takes the nearest to its base
    plain = by_arm(assignment, geo, {2: left, 3: right}, targets, [2, 3], {2: 1, 3: 1})
    assert plain.slots == {2: "screw.0", 3: "screw.1"}


def test_matching_is_the_largest() -> None:
    # the first entry's first choice is the only slot the second can take: it moves on to its second
    ok = {(0, "a"), (0, "b"), (1, "a")}
    assert matching([0, 1], ["a", "b"], lambda w, s: (w, s) in ok) == {0: "b", 1: "a"}
    assert len(matching([1, 1], ["a", "b"], lambda w, s: (w, s) in ok)) == 1
