"""Every output file is written whole or not at all: to a temporary name in
the same directory, flushed to disk, then renamed into place. A crash or an
error while writing leaves the previous file as it was (and no temporary).

>>> with atomic_path("r.parquet") as tmp:      # doctest: +SKIP
...     frame.to_parquet(tmp)
>>> with atomic_open("REPORT.md", "w") as f:   # doctest: +SKIP
...     f.write(text)

A file is replaced by one ``os.replace``, which is atomic. A directory (a
Zarr store) cannot replace a non-empty one in one rename: the old one is
renamed aside, the new one into place, and the old one deleted; a crash
between the two renames leaves the old one, complete, as ``.NAME.old-XXXXXXXX``
beside it.

Only what can be replaced is replaced (:func:`check_target`): a regular file
(a directory, for a directory), or nothing. A character device such as
``/dev/null`` is written through: the output is made whole in a private
temporary file, then copied into the device. Anything else that already
exists there (a FIFO, a socket, a block device, a directory where a file is
expected or a file where a directory is) is a :class:`~heli.errors.FileError`,
and so is every failure to write (a full disk, a read-only directory, a name
too long): each names the path and the cause.
"""

from __future__ import annotations

import os
import secrets
import shutil
import stat
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from ..errors import FileError

__all__ = ["atomic_path", "atomic_paths", "atomic_open", "save_figure", "check_target", "file_kind"]

#: Bytes copied per write into a device.
_CHUNK = 1 << 20


def file_kind(mode: int) -> str:
    """What an ``st_mode`` is, in words ("a regular file", "a FIFO", ...)."""
    for test, name in ((stat.S_ISREG, "a regular file"), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def check_target(path: str | os.PathLike, *, directory: bool = False) -> str:
    """What writing ``path`` does: ``"create"`` (nothing there), ``"replace"``
    (a regular file, or with ``directory`` a directory, renamed over) or
    ``"device"`` (a character device, written through). FileError for
    anything else already there, named with what it is."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return "create"
    except OSError as e:
        raise FileError(path, f"cannot write {str(path)!r}: {e.strerror or e}") from e
    if (stat.S_ISDIR(mode) if directory else stat.S_ISREG(mode)):
        return "replace"
    if stat.S_ISCHR(mode) and not directory:
        return "device"
    want = "a directory" if directory else "a regular file"
    raise FileError(path, f"refusing to write {str(path)!r}: it is {file_kind(mode)}, not {want}; "
                    "heli replaces only what it could have written")


def _sibling(path: Path, tag: str) -> Path:
    """A fresh hidden name beside ``path``; it keeps the suffix, from which
    some writers take the format (matplotlib's savefig)."""
    return path.with_name(f".{path.name}.{tag}-{secrets.token_hex(4)}{path.suffix}")


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _flush_to_disk(path: Path) -> None:
    """fsync a file, or every file of a directory tree (and, on POSIX, the
    directories, whose entries are data too)."""
    if not path.is_dir():
        _fsync(path)
        return
    for root, _, files in os.walk(path):
        for name in files:
            _fsync(Path(root) / name)
        if os.name == "posix":
            _fsync(Path(root))


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def _install(tmp: Path, path: Path, directory: bool) -> None:
    if not directory:
        os.replace(tmp, path)
        return
    aside = None
    if os.path.lexists(path):
        aside = _sibling(path, "old")
        os.rename(path, aside)
    try:
        os.rename(tmp, path)
    except BaseException:
        if aside is not None:
            os.rename(aside, path)
        raise
    if aside is not None:
        _remove(aside)


def _write_through(tmp: Path, device: Path) -> None:
    """Copy the whole output ``tmp`` into the character device ``device``."""
    with open(tmp, "rb") as src, open(device, "wb", buffering=0) as dst:
        while chunk := src.read(_CHUNK):
            view = memoryview(chunk)
            while view:
                view = view[dst.write(view):]


@contextmanager
def _failures_named(path: Path | str) -> Iterator[None]:
    """An OSError inside the block as a FileError naming ``path`` and the cause."""
    try:
        yield
    except OSError as e:
        cause = e.strerror or str(e) or type(e).__name__
        raise FileError(path, f"cannot write {str(path)!r}: {cause}") from e


def _temporary(path: Path, kind: str, directory: bool) -> Path:
    """A fresh empty file (or directory) to write ``path``'s output into:
    beside it, or, for a device, private in the system's temporary directory."""
    if kind == "device":
        fd, name = tempfile.mkstemp(prefix=".heli-", suffix=path.suffix)
        os.close(fd)
        return Path(name)
    tmp = _sibling(path, "tmp")
    if directory:
        os.mkdir(tmp)
    else:
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    return tmp


def _renamed(e: FileError, targets: list[Path], tmps: list[Path]) -> FileError:
    """A writer's FileError about one of the temporaries, told of its target."""
    for path, tmp in zip(targets, tmps):
        if e.path == str(tmp):
            return FileError(path, e.message.replace(str(tmp), str(path)))
    return e


@contextmanager
def atomic_paths(paths: Sequence[str | os.PathLike], *, directory: bool = False) -> Iterator[list[Path]]:
    """:func:`atomic_path` for a set of outputs that belong together (a
    result, its scenario and its metrics): temporaries for all of them, and
    only once the block has written every one of them without an error are
    they installed, one rename each, one after the other. An error anywhere
    leaves every previous file as it was."""
    targets = [Path(p) for p in paths]
    kinds = [check_target(p, directory=directory) for p in targets]
    tmps: list[Path] = []
    try:
        for path, kind in zip(targets, kinds):
            with _failures_named(path):
                tmps.append(_temporary(path, kind, directory))
        try:
            with _failures_named(targets[0] if len(targets) == 1 else ", ".join(map(str, targets))):
                yield list(tmps)
        except FileError as e:
            raise _renamed(e, targets, tmps) from e
        for path, kind, tmp in zip(targets, kinds, tmps):
            with _failures_named(path):
                if kind != "device":
                    _flush_to_disk(tmp)
                if check_target(path, directory=directory) == "device" != kind:  # made since the check
                    raise FileError(path, f"refusing to write {str(path)!r}: a device appeared there")
        for path, kind, tmp in zip(targets, kinds, tmps):
            with _failures_named(path):
                if kind == "device":
                    _write_through(tmp, path)
                else:
                    _install(tmp, path, directory)
    finally:
        for tmp in tmps:
            _remove(tmp)
    if os.name == "posix":
        for parent in {path.parent for path, kind in zip(targets, kinds) if kind != "device"}:
            _fsync(parent)  # the renames themselves


@contextmanager
def atomic_path(path: str | os.PathLike, *, directory: bool = False) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to (an empty file, or with
    ``directory`` an empty directory, created with the usual permissions);
    when the block ends without an error it is flushed to disk and renamed to
    ``path``, replacing what was there; on an error it is deleted. A
    character device at ``path`` is written through instead (the temporary
    file is then private, outside its directory); anything else there that
    is not what heli writes is a FileError (:func:`check_target`), as is
    every failure to write."""
    with atomic_paths([path], directory=directory) as (tmp,):
        yield tmp


@contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", **kwargs: Any) -> Iterator[IO]:
    """``open(path, mode)`` for writing ("w" or "wb"), through :func:`atomic_path`."""
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open writes a whole file: mode 'w' or 'wb', got {mode!r}")
    with atomic_path(path) as tmp, open(tmp, mode, **kwargs) as f:
        yield f


def save_figure(fig: Any, path: str | os.PathLike, **kwargs: Any) -> None:
    """``fig.savefig(path, **kwargs)`` (matplotlib) through :func:`atomic_path`,
    in the format of the suffix of ``path`` (PNG when it has none)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix[1:].lower() or "png", **kwargs)
