"""The cell YAML: the shipped cells, and one-line errors naming the key and the fault."""

from __future__ import annotations

from importlib import resources
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from atsg.errors import CellError
from atsg.plan.cell import TICKS, Holding, parse_cell, seconds, ticks
from tests.plan.helpers import CELLS, cell, cell_dict


@pytest.mark.parametrize("name", ["dual-arm", "single-arm"])
def test_shipped_cells_parse_and_match_the_packaged_copies(name: str) -> None:
    packaged = resources.files("atsg.plan").joinpath("cells", f"{name}.yaml").read_text(encoding="utf-8")
    assert packaged == (CELLS / f"{name}.yaml").read_text(encoding="utf-8")
    c = cell(name)
    assert c.holding is Holding.FIXTURE
    assert all({"gripper", "wrench"} <= set(a.tools) for a in c.arms)


def test_dual_arm_cell_in_ticks() -> None:
    c = cell()
    assert c.arm_names == ("left", "right")
    assert [a.start_tool for a in c.arms] == ["gripper", "wrench"]
    assert (c.pick, c.move, c.release, c.tool_change) == (1500, 2000, 500, 5000)
    insert = c.motion("insert")
    assert insert is not None and insert.time("caster") == 2500 and insert.time("cylinder") == 4000
    assert c.motion("weld") is None
    assert c.carriers("wrench") == (0, 1) and ticks(0.0005) in (0, 1)


def _arms(d: dict[str, Any]) -> list[dict[str, Any]]:
    arms: list[dict[str, Any]] = d["arms"]
    return arms


@pytest.mark.parametrize(("edit", "message"), [
    (lambda d: d["durations"].update(pick=-1), "durations.pick: a duration must be >= 0 (got -1)"),
    (lambda d: d.update(tool_change=-2.5), "tool_change: a duration must be >= 0 (got -2.5)"),
    (lambda d: d["motions"].update(place=-3), "motions.place: a duration must be >= 0 (got -3)"),
    (lambda d: d["motions"]["insert"]["parts"].update(caster=-1), "motions.insert.parts.caster: a duration"),
    (lambda d: d["motions"].update(glue="slow"), "motions.glue: a motion is a number of seconds or"),
    (lambda d: d.update(arms=[]), "arms: the cell needs at least one arm"),
    (lambda d: _arms(d)[1].update(name="left"), "arms.1.name: two arms are named 'left'"),
    (lambda d: _arms(d)[0].update(start_tool="hammer2"), "arms.0.start_tool: 'hammer2' is not among"),
    (lambda d: d.pop("durations"), "durations: missing"),
    (lambda d: d.update(holding="glue"), "holding: Input should be 'fixture' or 'arm'"),
    (lambda d: d.update(speed=2), "speed: Extra inputs are not permitted"),
])
def test_bad_cells_are_one_line_errors(edit: Any, message: str) -> None:
    data = cell_dict()
    edit(data)
    with pytest.raises(CellError) as err:
        parse_cell(data)
    assert str(err.value).startswith(message)
    assert "\n" not in str(err.value)


def test_holding_by_arm_needs_two_arms() -> None:
    with pytest.raises(CellError, match="holding: 'arm' ties up a second arm"):
        cell("single-arm", holding="arm")
    assert cell("dual-arm", holding="arm").holding is Holding.ARM


def test_start_tool_defaults_to_the_first_tool() -> None:
    data = cell_dict()
    del data["arms"][1]["start_tool"]
    assert parse_cell(data).arms[1].start_tool == "gripper"


def test_not_a_mapping() -> None:
    with pytest.raises(CellError, match="Input should be a valid dictionary"):
        parse_cell(["a", "list"])


@given(st.integers(-10**15, 10**15))
def test_whole_ticks_as_seconds_are_rounded_to_the_tick(t: int) -> None:
    assert seconds(t) == round(t / TICKS, 3)  # the fast path for whole ticks gives what rounding gives
