"""Every error atsg raises on purpose has one root, so callers can catch them all at once.

    AtsgError                       root; ``path`` names the file at fault when one is known
    ├── InputError(ValueError)      bad input: exit code 2 from the CLI
    │   ├── FileFormatError         missing file, not JSON/YAML, wrong types, bad values
    │   ├── CatalogError            a catalog that breaks its schema or its own rules
    │   ├── LabelError              a detection label that names no catalog type or alias
    │   ├── MissingActionError      a pair of types that must be joined but has no action rule
    │   ├── EmptyManualError        a manual with no instruction image
    │   ├── ProductError            a synth product description that breaks its schema or its steps
    │   ├── CellError               a robot cell that breaks its schema or lacks a tool or motion a unit needs
    │   ├── ManualError             a manual whose pages cannot be read or split (PDF, folder, manifest)
    │   ├── DetectorError           a detector's own input that cannot be used (template, ONNX, labels)
    │   └── BatchError              a batch's sources, output folder or engine that cannot be used
    ├── SchemaVersionError(ValueError)  an atsg.json of a schema version this code does not read
    └── PlanViolationError          a robot plan that breaks a constraint: exit code 1 from the CLI

The library raises these; only :mod:`atsg.cli` prints them (one line, ``file: fault``) and exits.
A result that was built but is not consistent (no single product, a count conflict) is not an
error: it comes back as a value with ``consistent=False`` and its ``warnings``.
"""

from __future__ import annotations

from pathlib import Path


class AtsgError(Exception):
    """Root of atsg's errors; ``path`` is the file at fault, when the fault lies in a file."""

    def __init__(self, message: str, path: str | Path | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.path = None if path is None else str(path)

    def with_path(self, path: str | Path) -> AtsgError:
        """Return the same error naming ``path``, keeping a path that is already set."""
        if self.path is None:
            self.path = str(path)
        return self

    def __str__(self) -> str:
        return f"{self.path}: {self.message}" if self.path else self.message


class InputError(AtsgError, ValueError):
    """Input that atsg cannot use; the CLI exits with code 2 and writes nothing."""


class FileFormatError(InputError):
    """A file that is missing, unreadable, not the expected format, or holds wrong types."""


class CatalogError(InputError):
    """A catalog that breaks its schema: a missing count, a rule naming an unknown type, ..."""


class LabelError(InputError, KeyError):
    """A detection label that is neither a catalog type nor an alias of one."""

    def __str__(self) -> str:  # KeyError would quote the message
        return AtsgError.__str__(self)


class MissingActionError(InputError, KeyError):
    """Two part types that the method must join, with no action rule to say how."""

    def __init__(self, main: str, part: str, path: str | Path | None = None) -> None:
        super().__init__(
            f"no action rule joins {part!r} onto {main!r}; add one under 'actions' "
            f"(main: {main}, part: {part}, or a '*' rule)",
            path,
        )
        self.main = main
        self.part = part

    def __str__(self) -> str:
        return AtsgError.__str__(self)


class EmptyManualError(InputError):
    """A manual without any instruction (assembly-step) image."""


class ProductError(InputError):
    """A product description for ``atsg synth`` that breaks its schema or cannot be assembled as written."""


class ManualError(InputError):
    """A manual that cannot be read: an unreadable or encrypted PDF, an empty folder, a blank page."""


class DetectorError(InputError):
    """A detector input that cannot be used: a missing template, a non-detector ONNX, unknown categories."""


class SchemaVersionError(AtsgError, ValueError):
    """An ``atsg.json`` written for a schema version this code does not read."""


class CellError(InputError):
    """A robot cell that breaks its schema, or lacks a tool or a motion duration that some unit needs."""


class PlanViolationError(AtsgError):
    """A robot plan that breaks a constraint (precedence, arm overlap, tool, part use); the CLI exits 1."""


class BatchError(InputError):
    """A batch that cannot start: a missing or duplicate manual, an --out among the sources, no engine."""
