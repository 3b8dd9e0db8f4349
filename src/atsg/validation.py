"""One line out of a pydantic ``ValidationError``: where the first fault is, and what it is."""

from __future__ import annotations

import re

from pydantic import ValidationError

# pydantic names our private model classes in some messages; a user knows only the file's keys.
_MODEL_NAME = re.compile(r" or instance of _\w+")


def describe(exc: ValidationError) -> str:
    """Return ``key.path: fault`` for the first error, noting how many more there are."""
    first = exc.errors()[0]
    where = ".".join(str(x) for x in first["loc"]) or "(top level)"
    fault = "missing" if first["type"] == "missing" else _MODEL_NAME.sub("", first["msg"])
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return f"{where}: {fault}{more}"
