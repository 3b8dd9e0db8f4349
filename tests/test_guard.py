"""The output guard (atsg.io.guard): any name becomes one safe, distinct file name; relative names that
would leave their folder are refused; a stranger's folder is not written into, nor an input replaced."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from atsg.errors import InputError
from atsg.io import guard, inputs
from atsg.io.files import AtomicDir, read_text

names = st.text(st.characters(codec=None, exclude_categories=()), min_size=1, max_size=300)


@settings(max_examples=400, deadline=None)
@given(names)
def test_any_name_becomes_one_plain_file_name(name: str) -> None:
    safe = guard.file_name(name, ".png")
    assert "/" not in safe and "\\" not in safe and "\0" not in safe and safe not in (".", "..")
    assert not safe.startswith(".") and len(safe.encode("utf-8")) <= 255
    assert guard.inside(Path("out"), f"images/{safe}") == Path("out", "images", safe)


@settings(max_examples=400, deadline=None)
@given(names, names)
def test_distinct_names_give_distinct_files(a: str, b: str) -> None:
    if a != b:
        assert guard.file_name(a) != guard.file_name(b)


def test_ordinary_names_are_kept_and_hostile_ones_escaped() -> None:
    assert guard.file_name("page-003-2~2", ".png") == "page-003-2~2.png"
    assert guard.file_name("back rest") == "back rest"
    assert guard.file_name("../../x") == "%2E.%2F..%2Fx"
    assert guard.file_name("CON", ".png") == "%43ON.png"
    assert guard.file_name("a%2Fb") != guard.file_name("a/b")
    with pytest.raises(InputError):
        guard.file_name("")


@pytest.mark.parametrize("name", ["../x", "/etc/x", "a/../../x", "a\0b", "", "a\\b", "\udc80"])
def test_write_names_that_leave_the_folder_are_refused(name: str) -> None:
    with pytest.raises(InputError):
        guard.inside(Path("out"), name)


def test_a_strangers_folder_is_not_written_and_an_input_not_replaced(tmp_path: Path) -> None:
    (tmp_path / "theirs").mkdir()
    (tmp_path / "theirs" / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not written by atsg"), AtomicDir(tmp_path / "theirs"):
        pass
    with AtomicDir(tmp_path / "ours") as stage:
        (stage / "a.txt").write_text("1")
    assert (tmp_path / "ours" / guard.MARKER).is_file()
    inputs.forget()
    read_text(tmp_path / "ours" / "a.txt")  # now an input of this "command"
    with pytest.raises(InputError, match="replace the input"), AtomicDir(tmp_path / "ours") as stage:
        (stage / "a.txt").write_text("2")
    assert (tmp_path / "ours" / "a.txt").read_text() == "1"
    inputs.forget()


def test_a_library_run_protects_its_inputs_for_the_call_only(tmp_path: Path) -> None:
    """Within a scope the files read are inputs the writers must not replace; after it they are not, so a
    caller that runs manual after manual in one process is not refused the second time, and the record
    does not grow run after run."""
    inputs.forget()
    before = tmp_path / "before.txt"
    before.write_text("0")
    read_text(before)
    with AtomicDir(tmp_path / "ours") as stage:
        (stage / "a.txt").write_text("1")
    with inputs.scope():
        read_text(tmp_path / "ours" / "a.txt")
        assert inputs.inputs_read() == {before.resolve(), (tmp_path / "ours" / "a.txt").resolve()}
        with pytest.raises(InputError, match="replace the input"), AtomicDir(tmp_path / "ours") as stage:
            (stage / "a.txt").write_text("2")
    assert inputs.inputs_read() == {before.resolve()}
    with AtomicDir(tmp_path / "ours") as stage:
        (stage / "a.txt").write_text("2")
    assert (tmp_path / "ours" / "a.txt").read_text() == "2"
    inputs.forget()
