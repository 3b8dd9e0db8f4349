"""Catalog validation: every fault is named by its key."""

from __future__ import annotations

from typing import Any

import pytest

from atsg.catalog import parse_catalog
from atsg.errors import CatalogError, LabelError
from atsg.model import Role
from tests.handmade import CABINET, catalog


def with_part(name: str, **fields: Any) -> dict[str, Any]:
    parts = {**CABINET["parts"], name: {**CABINET["parts"].get(name, {}), **fields}}
    return {**CABINET, "parts": parts}


@pytest.mark.parametrize(("data", "message"), [
    (with_part("side", count=0), "parts.side.count: Input should be greater than or equal to 1"),
    (with_part("side", role="panel"), "parts.side.role: Input should be 'body' or 'fastener'"),
    (with_part("side", cuont=2), "parts.side.cuont: Extra inputs are not permitted"),
    (with_part("side", hand=""), "parts.side.hand: String should have at least 1 character"),
    (with_part("side", rank=1.5), "parts.side.rank: Input should be a valid integer"),
    (with_part("*", role="body", rank=1, count=1, hand="g"), "parts: Value error, '*' is reserved"),
    (with_part("door", aliases=["side"]), "parts.door.aliases: 'side' already names 'side'"),
    ({**CABINET, "actions": [*CABINET["actions"], {"main": "*", "part": "screw", "motion": "drive"}]},
     "actions.4: the pair */screw already has rule 1"),
    ({**CABINET, "actions": []}, "actions: List should have at least 1 item"),
    ({k: v for k, v in CABINET.items() if k != "product"}, "product: missing"),
    ([1, 2], "(top level): Input should be a valid dictionary"),
])
def test_bad_catalogs_name_the_key_and_the_fault(data: Any, message: str) -> None:
    with pytest.raises(CatalogError) as info:
        parse_catalog(data)
    assert str(info.value).startswith(message)


def test_aliases_resolve_and_unknown_labels_list_the_choices() -> None:
    c = parse_catalog(with_part("door", aliases=["D."]))
    assert c.resolve("D.") == "door" and c.resolve("door") == "door"
    assert "D." in c.labels
    with pytest.raises(LabelError, match=r"unknown label 'drawer'; the catalog knows 'side', .*'D\.'"):
        c.resolve("drawer")


def test_any_body_outranks_any_fastener() -> None:
    c = catalog()
    assert c["screw"].rank > c["side"].rank and c["screw"].role is Role.FASTENER
    assert c["door"].precedence > c["screw"].precedence


def test_catalogs_compare_by_value() -> None:
    assert catalog() == catalog() and catalog() != catalog(regroup=False)
