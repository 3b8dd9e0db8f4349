"""The event-based YAML reader (atsg.io.yaml_events) gives exactly what yaml.safe_load gives, or steps aside."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from atsg.errors import FileFormatError
from atsg.io import strict
from atsg.io.files import read_yaml
from atsg.io.yaml_events import UNHANDLED, load_plain
from atsg.limits import YAML_NESTING

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# Plain scalars whose value depends on YAML 1.1's rules as PyYAML reads them: booleans beyond
# true/false, octal and sexagesimal numbers, underscores, exponents with and without a sign or a dot,
# dates and times, nulls, the merge and value keys, and text that only looks like one of these.
TRICKY = ("yes", "No", "ON", "off", "y", "n", "true", "False", "~", "null", "Null", "NULL", "", "010", "0o17",
          "0x1F", "0b101", "1_000", "190:20:30", "1e5", "1.0e5", "1.0e+5", "-.5", ".5", "1.", "+1", "-0",
          ".inf", "-.Inf", ".nan", "2024-01-31", "2024-01-31 10:20:30", "2001-12-14t21:59:43.10-05:00", "<<",
          "=", "0.1", "12345678901234567890123", "seat", "screw x4", "a b", "caster_5", "S. P.")


def same(a: Any, b: Any) -> bool:
    """Equal in value and in type, NaN included (repr tells 1 from 1.0 and True, and writes nan alike)."""
    return repr(a) == repr(b)


def plain_or_refused(text: str) -> Any:
    """Return ``load_plain(text)``; when it refuses the document (atsg.io.strict: a number that is not
    finite or too large, a lone surrogate, a key given twice), check that the slow path refuses it too
    and return ``REFUSED``."""
    try:
        return load_plain(text)
    except FileFormatError:
        with pytest.raises((FileFormatError, yaml.YAMLError)):  # refused too, or not YAML at all
            strict.check_value(yaml.load(text, Loader=strict.STRICT_PURE), YAML_NESTING)
        return REFUSED


REFUSED = object()


scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True),
                    st.sampled_from(TRICKY), st.text(st.characters(codec="utf-8"), max_size=8))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.one_of(st.sampled_from(TRICKY), st.text(max_size=5),
                                                           st.integers()), inner, max_size=4)), max_leaves=20)


@pytest.mark.slow
@SETTINGS
@given(values, st.sampled_from((None, True, False)))
def test_what_safe_dump_writes_reads_back_as_safe_load_reads_it(value: Any, flow: bool | None) -> None:
    text = yaml.safe_dump(value, default_flow_style=flow, allow_unicode=True)
    got = plain_or_refused(text)
    assert got is not UNHANDLED
    assert got is REFUSED or same(got, yaml.safe_load(text))


@st.composite
def raw_documents(draw: st.DrawFn) -> str:
    """Text as a person writes it: tricky scalars unquoted, in block and flow style, nested."""
    token = st.one_of(st.sampled_from(TRICKY), st.text("ab1:-#'\" ", max_size=4))
    lines = []
    for i in range(draw(st.integers(0, 5))):
        shape = draw(st.sampled_from(("plain", "flow list", "flow map", "nested", "quoted")))
        t = draw(token)
        if shape == "plain":
            lines.append(f"k{i}: {t}")
        elif shape == "flow list":
            lines.append(f"k{i}: [{t}, {draw(token)}]")
        elif shape == "flow map":
            lines.append(f"k{i}: {{{t}: {draw(token)}, x: 1}}")
        elif shape == "nested":
            lines.append(f"{t}:\n  - {draw(token)}\n  - {{role: body, count: {draw(token)}}}")
        else:
            lines.append(f"k{i}: '{t}'")
    return "\n".join(lines) + "\n"


@SETTINGS
@given(raw_documents())
def test_hand_written_documents_read_as_safe_load_reads_them_or_step_aside(text: str) -> None:
    got = plain_or_refused(text)
    try:
        want = yaml.safe_load(text)
    except yaml.YAMLError:
        assert got is UNHANDLED or got is REFUSED  # worded by yaml.load, or a refused value found first
        return
    assert got is UNHANDLED or got is REFUSED or same(got, want)


@pytest.mark.parametrize("text", [
    "a: &x 1\nb: *x\n",                      # anchors and aliases
    "a: !!str 5\n",                           # an explicit tag
    "base: &b {role: body}\nseat:\n  <<: *b\n",  # a merge key
    "a: <<\n",                                # the merge tag as a value
    "a: =\n",                                 # the value tag
    "? [1, 2]\n: x\n",                        # a key that is a list
    "a: 1\n---\nb: 2\n",                      # two documents
    "a: [1, 2\n",                             # a syntax error
])
def test_what_it_leaves_to_yaml_load(text: str, tmp_path: Path) -> None:
    assert load_plain(text) is UNHANDLED
    path = tmp_path / "f.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        want = yaml.safe_load(text)
    except yaml.YAMLError:
        return
    assert same(read_yaml(path), want)  # read_yaml still reads it, by yaml.load


@pytest.mark.parametrize("path", sorted([*ROOT.glob("examples/*/*.yaml"), *ROOT.glob("cells/*.yaml"),
                                         *ROOT.glob("src/atsg/**/*.yaml")]),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_every_bundled_yaml_file_is_read_by_events(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    got = load_plain(text)
    assert got is not UNHANDLED and same(got, yaml.safe_load(text))
