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
"""

from __future__ import annotations

import os
import secrets
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

__all__ = ["atomic_path", "atomic_open", "save_figure"]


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


@contextmanager
def atomic_path(path: str | os.PathLike, *, directory: bool = False) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to (an empty file, or with
    ``directory`` an empty directory, created with the usual permissions);
    when the block ends without an error it is flushed to disk and renamed to
    ``path``, replacing what was there; on an error it is deleted."""
    path = Path(path)
    tmp = _sibling(path, "tmp")
    if directory:
        os.mkdir(tmp)
    else:
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    try:
        yield tmp
        _flush_to_disk(tmp)
        _install(tmp, path, directory)
    except BaseException:
        _remove(tmp)
        raise
    if os.name == "posix":
        _fsync(path.parent)  # the rename itself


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
