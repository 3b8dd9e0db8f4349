"""One line out of a pydantic ``ValidationError``: where the first fault is, and what it is."""

from __future__ import annotations

import re

from pydantic import ValidationError

# pydantic names our private model classes and union branches in some messages and locations; a user
# knows only the file's keys.
_MODEL_NAME = re.compile(r" or instance of _\w+")
_BRANCH = re.compile(r"^(list|tuple|dict)\[|^_[A-Z]")


def describe(exc: ValidationError, prefix: tuple[int | str, ...] = ()) -> str:
    """Return ``key.path: fault`` for the first error, noting how many more there are; ``prefix`` is
    the location of the validated value inside its file."""
    first = exc.errors()[0]
    loc = (*prefix, *(x for x in first["loc"] if not (isinstance(x, str) and _BRANCH.match(x))))
    where = ".".join(str(x) for x in loc) or "(top level)"
    fault = "missing" if first["type"] == "missing" else _MODEL_NAME.sub("", first["msg"])
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return f"{where}: {fault}{more}"
