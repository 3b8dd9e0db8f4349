"""The report's 3D replay of a simulated run: its data (thinned, never inventing a pose), and the page in
Chromium, posed at chosen times and held to what MuJoCo recorded: the tool centre point where MuJoCo puts it
for the recorded joints, a carried part moving with the gripper, every part at its slot at the end."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from atsg.errors import FileFormatError
from atsg.report import render
from atsg.report.replay import _thin, replay_data
from tests.test_report_fixtures import synthetic_graph

# --- the data (no browser, no MuJoCo) ---------------------------------------------------------------


def _sim(**changes: Any) -> dict[str, Any]:
    """A hand-made sim.json value: one arm, 0.02 s samples over 1 s, one part that moves in [0.2, 0.4] only."""
    times = [round(0.02 * k, 4) for k in range(51)]
    track = [[0.0, 0.1, 0.0, 0.0, 1, 0, 0, 0]]
    track += [[t, 0.1 + (t - 0.2), 0.0, 0.0, 1, 0, 0, 0] for t in times if 0.2 <= t <= 0.4]
    value: dict[str, Any] = {
        "schema": "atsg-sim/1", "times": times, "arms": [{"arm": "a", "q": [[t, 0, 0, 0, 0, 0] for t in times]}],
        "parts": [{"slot": "p.0", "type": "p", "instance": "o1", "track": track, "final": track[-1][1:]}],
        "tools": {"a": [[0.0, "gripper"]]}, "events": [{"t": 0.2, "event": "grasp", "slot": "p.0"}],
        "executed": {"a": [{"kind": "pick", "unit": "u1", "part_instance": "o1", "start": 0.1, "end": 0.5,
                            "scheduled": [0.0, 0.3]}]},
        "metrics": {"executed_makespan": 1.0}, "scene": {"bodies": [], "geoms": [], "sites": [], "meshes": []},
    }
    value.update(changes)
    return value


def test_thinning_keeps_the_ends_the_rate_and_the_sample_before_a_pause() -> None:
    assert _thin([0.0, 0.02, 0.04, 0.06, 0.08, 0.1], 0.04) == [0, 2, 4, 5]
    # a track that pauses from 0.02 to 5.0: the sample at 0.02 stays, or the page would move it over 5 s
    assert _thin([0.0, 0.02, 5.0, 5.02, 5.04], 0.04) == [0, 1, 2, 4]
    assert _thin([], 0.04) == [] and _thin([3.0], 0.04) == [0]


def test_replay_data_thins_to_the_frame_rate_and_keeps_every_pose_it_had() -> None:
    data = replay_data(_sim(), fps=25)
    assert data["times"][0] == 0.0 and data["times"][-1] == 1.0
    assert np.allclose(np.diff(data["times"]), 0.04)
    q = np.array(data["q"]["a"]).reshape(-1, 6)
    assert np.allclose(q[:, 0], data["times"])  # each row is the recording's row at its time
    track = np.array(data["parts"]["p.0"]["track"]).reshape(-1, 8)
    assert track[0, 0] == 0.0 and track[1, 0] == 0.2  # the pause before the grasp is kept whole
    assert np.allclose(track[1:, 1], 0.1 + (track[1:, 0] - 0.2))
    assert track[-1, 0] == 0.4 and data["parts"]["p.0"]["final"] == [0.3, 0.0, 0.0, 1, 0, 0, 0]
    assert data["executed"]["a"] == [[0.1, 0.5, "pick", "u1", "o1", 0.0, 0.3]]


def test_a_run_that_stopped_or_has_no_scene_is_refused_with_why() -> None:
    with pytest.raises(FileFormatError, match="the simulated run stopped: arm a cannot reach"):
        replay_data(_sim(error="arm a cannot reach part p.0"))
    with pytest.raises(FileFormatError, match="no scene"):
        replay_data(_sim(scene=None))
    with pytest.raises(FileFormatError, match=r"not a sim\.json"):
        replay_data(_sim(times=None))


def test_the_page_carries_three_js_only_with_a_run_and_names_a_run_it_cannot_replay() -> None:
    graph = synthetic_graph(2)
    plain = render(graph)
    assert 'id="tabb-replay"' not in plain and "three.js" not in plain
    named = render(graph, replay_problem="sim/sim.json: the simulated run stopped")
    assert 'id="tabb-replay"' in named and "the simulated run stopped" in named and "three.js" not in named
    page = render(graph, replay=replay_data(_sim()))
    assert 'id="atsg-replay"' in page and "three.js r187" in page and "</script>" not in page.split(
        'id="atsg-replay">')[1].split("</script>")[0]


# --- the page in Chromium, on a real simulated run --------------------------------------------------

pytest.importorskip("mujoco")
pytest.importorskip("ompl")

from tests.test_report_browser import Page, browser, shoot, shots  # noqa: E402, F401 (fixtures)
from tests.test_sim import _plan_dir  # noqa: E402


@pytest.fixture(scope="module")
def sim_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tiny product (plate, block, screw) simulated on the single-arm cell by ``atsg sim``, and its
    folder's report by ``atsg report`` (the folder holds atsg.json and plan.json: sim copies them)."""
    from typer.testing import CliRunner

    from atsg.cli import app

    tmp = tmp_path_factory.mktemp("replay")
    out = tmp / "sim"
    res = CliRunner().invoke(app, ["sim", str(_plan_dir(tmp / "in")), "--out", str(out), "--no-video"])
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(app, ["report", str(out)])
    assert res.exit_code == 0, res.output
    return out


@pytest.fixture()
def replay(browser: Any, sim_run: Path) -> Iterator[Page]:  # noqa: F811 (the fixture imported above)
    page = Page(browser, sim_run / "report.html")
    page.page.locator("#tabb-replay").click()
    yield page
    page.close()


def _tcp_by_mujoco(run: Path, value: dict[str, Any], k: int) -> dict[str, np.ndarray]:
    """Each arm's tool centre point where MuJoCo puts it for the joints recorded at ``times[k]``."""
    import mujoco

    from atsg.cli.sim_cmd import _prepare

    _, _, prep, _ = _prepare(run / "atsg.json", run / "plan.json", run / "geometry.yaml", str(run / "cell.yaml"))
    model = mujoco.MjModel.from_xml_string(prep.xml)
    data = mujoco.MjData(model)
    t = value["times"][k]
    out = {}
    for arm in value["arms"]:
        for j in range(6):
            joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{arm['arm']}/j{j + 1}")
            data.qpos[model.jnt_qposadr[joint]] = arm["q"][k][j]
    mujoco.mj_kinematics(model, data)
    for arm in value["arms"]:
        tool = next(x for t0, x in reversed(value["tools"][arm["arm"]]) if t0 <= t)
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{arm['arm']}/tcp/{tool}")
        out[arm["arm"]] = data.site_xpos[site].copy()
    return out


def _angle(q1: list[float], q2: list[float]) -> float:
    return math.degrees(2 * math.acos(min(1.0, abs(float(np.dot(q1, q2))))))


@pytest.mark.slow
def test_the_replay_poses_the_arm_where_mujoco_does(replay: Page, sim_run: Path) -> None:
    value = json.loads((sim_run / "sim.json").read_text())
    for k in (0, len(value["times"]) // 3, 2 * len(value["times"]) // 3):
        k -= k % 2  # a sample the page kept (every other one of the 50 Hz recording)
        state = replay.js("(t) => atsgReplay.setTime(t)", value["times"][k])
        for arm, where in _tcp_by_mujoco(sim_run, value, k).items():
            assert np.linalg.norm(np.array(state["tcp"][arm]) - where) < 2e-4, (k, arm, state["tcp"][arm], where)


@pytest.mark.slow
def test_the_slider_moves_the_arm_and_a_carried_part_with_the_gripper(replay: Page, sim_run: Path,
                                                                       shots: Path) -> None:  # noqa: F811
    value = json.loads((sim_run / "sim.json").read_text())
    grasp = next(e for e in value["events"] if e["event"] == "grasp" and e["slot"] == "block.0")
    join = next(e for e in value["events"] if e["event"] == "join" and e["slot"] == "block.0")
    slot_of = value["assignment"]

    def doing(t: float) -> str:  # what sim.json says the arm does at t
        e = next((e for e in value["executed"]["arm"] if e["start"] <= t < e["end"]), None)
        return "idle" if e is None else f"{e['kind']} \u00b7 {e['unit']} \u00b7 {slot_of[str(e['part_instance'])]}"

    slider = replay.page.locator("#replay-time")
    seen = []
    for f in (0.25, 0.5, 0.75):
        t = grasp["t"] + 0.1 + f * (join["t"] - grasp["t"] - 0.2)
        slider.evaluate("(el, t) => { el.value = t; el.dispatchEvent(new Event('input')); }", t)
        assert float(replay.page.locator("body").get_attribute("data-replay-time") or -1) == pytest.approx(t)
        state = replay.js("atsgReplay.state()")
        assert state["now"]["arm"] == doing(t), t
        # the plan's Gantt chart and the graph follow, at the plan's time of the primitive being done
        unit = next((e["unit"] for e in value["executed"]["arm"] if e["start"] <= t < e["end"]), None)
        if unit is not None:
            assert unit in (replay.page.locator("body").get_attribute("data-current") or "").split(), (t, unit)
        seen.append((np.array(state["tcp"]["arm"]), np.array(state["parts"]["block.0"][:3]), state["now"]["arm"]))
    tcps, parts, now = zip(*seen, strict=True)
    assert np.linalg.norm(tcps[0] - tcps[2]) > 0.01  # the arm moved, and the block with it
    assert np.linalg.norm(parts[0] - parts[2]) > 0.01
    gaps = [float(np.linalg.norm(p - c)) for p, c in zip(parts, tcps, strict=True)]
    assert max(gaps) - min(gaps) < 5e-4, gaps  # held: at one distance from the tool centre point
    assert any(d.startswith(("move", "motion")) for d in now), now
    assert "arm" in replay.text("#replay-now")
    shoot(replay.page, shots, "replay-carry.png")
    before = replay.js("atsgReplay.state()")["t"]
    replay.page.locator("#replay-play").click()
    replay.page.wait_for_timeout(400)
    replay.page.locator("#replay-play").click()
    assert replay.js("atsgReplay.state()")["t"] > before


@pytest.mark.slow
def test_at_the_end_every_part_is_at_its_slot(replay: Page, sim_run: Path, shots: Path) -> None:  # noqa: F811
    from atsg.cli.sim_cmd import _prepare
    from atsg.sim.geometry import matrix_to_quat

    value = json.loads((sim_run / "sim.json").read_text())
    _, _, prep, _ = _prepare(sim_run / "atsg.json", sim_run / "plan.json", sim_run / "geometry.yaml",
                             str(sim_run / "cell.yaml"))
    state = replay.js("atsgReplay.setTime(atsgReplay.end())")
    assert state["now"]["arm"] == "idle"
    assert set(state["parts"]) == {p["slot"] for p in value["parts"]} == set(prep.finals)
    for p in value["parts"]:
        shown = state["parts"][p["slot"]]
        assert np.linalg.norm(np.array(shown[:3]) - p["final"][:3]) < 1e-4, p["slot"]  # what physics ended with
        assert _angle(shown[3:], p["final"][3:]) < 0.05, p["slot"]
        slot = prep.finals[p["slot"]]
        assert np.linalg.norm(np.array(shown[:3]) - slot[:3, 3]) < 1e-3, p["slot"]  # at its slot, within 1 mm
        assert _angle(shown[3:], list(matrix_to_quat(slot[:3, :3]))) < 1.0, p["slot"]
    shoot(replay.page, shots, "replay-end.png")
