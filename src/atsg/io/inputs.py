"""The one way atsg opens an input file: a regular file, under its size limit, inside its folder.

Every reader (YAML, JSON, text, page images, templates, PDFs) comes through :func:`read_bytes` or
:func:`checked`, which

- stat the path first, so that a device (``/dev/zero`` reads forever) or a FIFO (opening one for
  reading blocks until someone writes) is refused without being opened;
- refuse a file over its size limit (:mod:`atsg.limits`) before reading a byte of it, and read at
  most that many bytes even if it grows meanwhile;
- with ``root``, refuse a path that resolves outside that folder, through ``..``, an absolute path
  or a symbolic link leaving it (a catalog's templates, a manifest's pages, a run folder's images):
  a file given by someone else must not make atsg read, and embed in a report, what lies beside it.
  :func:`outside_allowed` lifts that (``atsg run --allow-outside``);
- remember every file read, so that the writers (:mod:`atsg.io.guard`) never replace an input.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import stat
from collections.abc import Iterator
from pathlib import Path

from .. import limits
from ..errors import FileFormatError

_outside = contextvars.ContextVar("atsg_outside_allowed", default=False)
_read: set[Path] = set()  # the resolved paths read since the last forget(), for the writers' guard


@contextlib.contextmanager
def outside_allowed(allowed: bool = True) -> Iterator[None]:
    """Within the block, let ``root`` confinement pass paths outside their folder (when ``allowed``)."""
    token = _outside.set(allowed)
    try:
        yield
    finally:
        _outside.reset(token)


def allow_outside(allowed: bool) -> None:
    """Let ``root`` confinement pass paths outside their folder, or not, until :func:`forget`."""
    _outside.set(allowed)


def forget() -> None:
    """Start a new command: no file has been read yet, and confinement holds."""
    _read.clear()
    _outside.set(False)


@contextlib.contextmanager
def scope() -> Iterator[None]:
    """Within the block, record reads as one run of its own: on leaving it, the files read inside are
    forgotten again (those read before stay). A library caller that runs manual after manual in one
    process (a plain loop, a notebook, a Ray worker that takes task after task) would otherwise have
    every earlier run's files protected as inputs of the next, and the record grow without end."""
    saved = set(_read)
    try:
        yield
    finally:
        _read.clear()
        _read.update(saved)


def release(path: str | Path) -> None:
    """Forget that ``path`` was read: it is the command's own record, read in order to be written anew
    (a batch's ``batch.json``), which the writers' guard must then let it replace."""
    _read.discard(Path(path).resolve())


def inputs_read() -> frozenset[Path]:
    """Return the resolved paths of every file read since :func:`forget`."""
    return frozenset(_read)


def confined(path: Path, root: Path, what: str = "file") -> Path:
    """Return ``path`` resolved (symbolic links followed); raise :class:`FileFormatError` when it lies
    outside ``root`` (unless :func:`outside_allowed`)."""
    resolved = path.resolve()
    if not _outside.get():
        base = root.resolve()
        if resolved != base and base not in resolved.parents:
            link = " (through a symbolic link)" if _links(path) else ""
            raise FileFormatError(f"this {what} lies outside {root}{link}; atsg reads only files inside "
                                  "the folder that names them (atsg run --allow-outside lifts this)", path)
    return resolved


def _links(path: Path) -> bool:
    return any(p.is_symlink() for p in (path, *path.parents) if p != p.parent)


def checked(path: str | Path, cap: int, root: Path | None = None, what: str = "file") -> Path:
    """Return ``path`` when it is a regular file of at most ``cap`` bytes (inside ``root`` if given)
    and remember it as read; raise :class:`FileFormatError` naming it otherwise. Nothing is opened."""
    p = Path(path)
    if "\0" in str(p):
        raise FileFormatError("a file name cannot hold a NUL character", repr(str(p)))
    resolved = confined(p, root, what) if root is not None else p.resolve()
    try:
        st = os.stat(p)
    except FileNotFoundError:
        dangling = " (a symbolic link to nothing)" if p.is_symlink() else ""
        raise FileFormatError(f"no such file{dangling}", p) from None
    except NotADirectoryError:
        raise FileFormatError("no such file (a part of the path is a file)", p) from None
    except OSError as exc:
        raise FileFormatError(f"cannot read: {exc.strerror}", p) from None
    if stat.S_ISDIR(st.st_mode):
        raise FileFormatError("is a folder, not a file", p)
    if not stat.S_ISREG(st.st_mode):
        raise FileFormatError("not a regular file (a device, FIFO or socket): atsg reads only files", p)
    if st.st_size > cap:
        raise limits.LimitError(f"{st.st_size / limits.MB:,.1f} MB is over atsg's limit of "
                                f"{cap / limits.MB:,.0f} MB for a {what}", p)
    _read.add(resolved)
    return p


def read_bytes(path: str | Path, cap: int, root: Path | None = None, what: str = "file") -> bytes:
    """Return the bytes of ``path`` after :func:`checked`; raise :class:`FileFormatError` naming it."""
    p = checked(path, cap, root, what)
    try:
        # O_NONBLOCK: a FIFO put in the file's place since the stat does not block the open.
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise FileFormatError(f"cannot read: {exc.strerror}", p) from None
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise FileFormatError("not a regular file (a device, FIFO or socket): atsg reads only files", p)
        try:
            # read(n) allocates n bytes first: ask for the size the file has (and a byte to see it grow)
            data = f.read(min(st.st_size, cap) + 1)
            if len(data) > st.st_size:  # it grew since: read on, to the cap at most
                data += f.read(cap + 1 - len(data))
        except OSError as exc:
            raise FileFormatError(f"cannot read: {exc.strerror}", p) from None
    if len(data) > cap:
        raise limits.LimitError(f"over atsg's limit of {cap / limits.MB:,.0f} MB for a {what}", p)
    return data
