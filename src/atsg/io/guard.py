"""Where atsg may write: the one guard every writer goes through.

- :func:`file_name` maps any name that becomes a file name (a part type, a region, an image, a
  product) to one that stays inside its folder: ``../x``, ``/etc/x``, NUL, control characters, a
  lone surrogate, ``CON`` and a 300-character name all become plain, distinct file names.
- :func:`open_stage` is how :class:`~atsg.io.files.AtomicDir` makes its staging folder, after
  :func:`claim_folder`:
  ``--out`` must be a folder that can be made (not a file, not under a file, not a dangling link),
  and an existing one must be empty or ours (it holds :data:`MARKER`, which every output folder
  gets, its staging folder too), so that a mistyped ``--out`` never replaces a stranger's files.
- :func:`commit_folder` is called before the staged files are moved in: none may replace a file
  read as input (:mod:`atsg.io.inputs` remembers them), nor a folder holding one.
- :func:`claim_file` does the same for a single output file (``atsg eval --json FILE``).
- :func:`inside` is what :func:`~atsg.io.files.write_files` checks every relative name with.
"""

from __future__ import annotations

import hashlib
import os
import re
import stat
import tempfile
from pathlib import Path, PurePosixPath

from .. import limits
from ..errors import FileFormatError, InputError
from .inputs import inputs_read

MARKER = ".atsg"
MARKER_TEXT = "This folder was written by atsg; atsg may write into it again.\n"
LEGACY = "atsg.json"  # what every build or run folder written before the marker holds: ours too

# Characters kept as they are in a file name: letters and digits of any script, and a few marks that
# no file system treats specially. Everything else is written %XX (its UTF-8 bytes), so the mapping
# is one to one: "a/b" and "a%2Fb" stay distinct.
_SAFE = re.compile(r"[\w\-+=,~ ()\[\]@!#$&']", re.UNICODE)
_RESERVED = frozenset({"CON", "PRN", "AUX", "NUL", *(f"COM{i}" for i in range(10)), *(f"LPT{i}" for i in range(10))})


def _escape(ch: str) -> str:
    return "".join(f"%{b:02X}" for b in ch.encode("utf-8", "surrogatepass"))


def file_name(name: str, suffix: str = "") -> str:
    """Return ``name`` + ``suffix`` as one safe file name (no folder part), the same for the same name
    and distinct for distinct names; raise :class:`InputError` for an empty name.

    A name of letters, digits, ``-``, ``_`` and ``.`` (not leading) is kept as it is, so ordinary
    names give the files they always gave.
    """
    if not name:
        raise InputError("an empty name cannot name a file")
    out = [ch if (_SAFE.fullmatch(ch) and ch.isprintable()) or (ch == "." and i > 0) else _escape(ch)
           for i, ch in enumerate(name)]
    if out[-1] in (" ", "."):  # Windows drops a trailing dot or space
        out[-1] = _escape(out[-1])
    safe = "".join(out)
    if safe.split(".")[0].upper() in _RESERVED:  # CON.png is the console on Windows
        safe = _escape(safe[0]) + safe[1:]
    encoded = safe.encode("utf-8")
    if len(encoded) > limits.NAME_BYTES:
        digest = hashlib.sha256(name.encode("utf-8", "surrogatepass")).hexdigest()[:16]
        safe = encoded[:limits.NAME_BYTES - 17].decode("utf-8", "ignore") + "~" + digest
    return safe + suffix


def _encodes(name: str) -> bool:
    try:
        name.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def inside(folder: Path, name: str) -> Path:
    """Return ``folder / name`` for a relative ``name`` whose every part is a plain file name; raise
    :class:`InputError` for one that would leave ``folder`` (``..``, absolute, NUL, empty parts)."""
    parts = PurePosixPath(name).parts
    if (not parts or name.startswith(("/", "\\")) or "\0" in name or "\\" in name
            or any(p in ("", ".", "..") for p in parts) or not _encodes(name)):
        raise InputError(f"{name!a} is not a file name inside the output folder")
    return folder.joinpath(*parts)


def _kind(p: Path) -> int | None:
    try:
        return os.lstat(p).st_mode
    except FileNotFoundError:
        return None
    except NotADirectoryError:  # a part of the path is a file
        return -1


def claim_folder(target: Path) -> None:
    """Raise :class:`InputError` naming ``target`` unless atsg may write its outputs into it (see the
    module's docstring)."""
    if "\0" in str(target):
        raise InputError("a folder name cannot hold a NUL character")
    mode = _kind(target)
    if mode == -1:
        raise InputError("cannot be a folder: a part of the path is a file", target)
    if mode is not None and stat.S_ISLNK(mode) and not target.exists():
        raise InputError("the output folder is a symbolic link to nothing", target)
    if mode is None:
        _check_ancestors(target)
        return
    if not target.is_dir():
        raise InputError("is a file, not a folder; give a folder to write into", target)
    if not os.access(target, os.W_OK | os.X_OK):
        raise InputError("the output folder is not writable", target)
    if (target / MARKER).is_file() or (target / LEGACY).is_file():
        return
    if any(True for _ in target.iterdir()):
        raise InputError("the folder exists and was not written by atsg (it has no .atsg file): give an empty "
                         "or new folder, so that nothing of yours is replaced", target)


def _check_ancestors(target: Path) -> None:
    for up in target.absolute().parents:
        mode = _kind(up)
        if mode is None:
            continue
        if mode == -1 or not up.is_dir():
            raise InputError(f"cannot be made: {up} is a file, not a folder", target)
        if not os.access(up, os.W_OK | os.X_OK):
            raise InputError(f"cannot be made: {up} is not writable", target)
        return


def open_stage(target: Path) -> Path:
    """Return a new staging folder for ``target`` (beside it, hidden), once :func:`claim_folder` allows
    writing there; it holds the marker already, so that it is ours too (a writer may stage into it)."""
    claim_folder(target)
    parent = target.parent
    parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=parent))
    (stage / MARKER).write_text(MARKER_TEXT, encoding="utf-8")
    return stage


def commit_folder(target: Path, stage: Path) -> None:
    """Before ``stage``'s files move into ``target``: raise :class:`InputError` if one would replace an
    input or a folder holding one."""
    read = inputs_read()
    if read:
        base = target.resolve()
        for item in stage.iterdir():
            dest = base / item.name
            for p in read:
                if p == dest or dest in p.parents:
                    raise InputError(f"writing {item.name} would replace the input {p}: give another --out",
                                     target)


def claim_file(path: Path) -> None:
    """Raise :class:`FileFormatError` naming ``path`` unless a single output file may be written there:
    not a folder, not an input, in a folder that exists or can be made."""
    if "\0" in str(path):
        raise InputError("a file name cannot hold a NUL character")
    mode = _kind(path)
    if mode == -1:
        raise FileFormatError("cannot be written: a part of the path is a file", path)
    if mode is not None and stat.S_ISDIR(os.stat(path).st_mode if path.exists() else 0):
        raise FileFormatError("is a folder: give a file name to write", path)
    if mode is not None and not stat.S_ISREG(mode) and not stat.S_ISLNK(mode):
        raise FileFormatError("is not a regular file: give a file name to write", path)
    if path.resolve() in inputs_read():
        raise FileFormatError("is an input of this command: give another file to write", path)
    if mode is None:
        _check_ancestors(path)


def write_file(path: Path, text: str) -> None:
    """Write ``text`` to the single output file ``path`` atomically (a temporary file beside it, renamed),
    once :func:`claim_file` allows it."""
    claim_file(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
