"""What every public loader shares: a failure while reading a file becomes a
:class:`~heli.errors.FileError` naming the file and what is wrong, a TOML
syntax error a :class:`~heli.errors.ConfigError` naming the file and the
line, and an invalid configuration inside the file a ConfigError that keeps
its field and names the file too."""

from __future__ import annotations

import os
import tokenize
import tomllib
import zipfile
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from ..errors import ConfigError, FileError, HeliError

__all__ = ["READ_ERRORS", "reading", "read_toml", "regular_file"]

#: What reading a damaged or foreign file raises (OSError: missing, a
#: directory, unreadable; the rest: contents that are not what they should be;
#: pyarrow's, xarray's and zarr's errors derive from these).
READ_ERRORS = (OSError, EOFError, ValueError, KeyError, IndexError, TypeError, AttributeError,
               NotImplementedError, zipfile.BadZipFile, zlib.error,
               # numpy parses a damaged .npy member's header with tokenize
               tokenize.TokenError, SyntaxError)


def regular_file(path: str | os.PathLike, what: str, max_bytes: int) -> int:
    """The size of ``path`` once checked that it is a regular file of at most
    ``max_bytes`` (so that reading it neither blocks on a FIFO nor fills the
    memory from a device); FileError naming it otherwise."""
    import stat

    name = os.fspath(path)
    try:
        st = os.stat(name)
    except FileNotFoundError:
        raise FileError(name, f"no such {what}: {name!r}") from None
    except OSError as e:
        raise FileError(name, f"{name!r} is not a readable {what}: {e.strerror or e}") from e
    if not stat.S_ISREG(st.st_mode):
        from .atomic import file_kind

        raise FileError(name, f"{name!r} is {file_kind(st.st_mode)}, not a {what} (a regular file)")
    if st.st_size > max_bytes:
        raise FileError(name, f"{name!r} holds {st.st_size} bytes, more than a {what} may "
                        f"({max_bytes} bytes)")
    return st.st_size


@contextmanager
def reading(path: str | os.PathLike, what: str) -> Iterator[None]:
    """Read ``path`` as ``what`` ("heli result", "sweep spec", ...) inside this
    block: every failure is re-raised as a HeliError that names the file."""
    name = os.fspath(path)
    try:
        yield
    except ConfigError as e:
        raise ConfigError(e.field, e.value, f"{name}: {e.message}") from None
    except HeliError:
        raise
    except READ_ERRORS as e:
        if isinstance(e, FileNotFoundError) and not os.path.lexists(name):
            raise FileError(name, f"no such {what}: {name!r}") from None
        raise FileError(name, f"{name!r} is not a readable {what}: {type(e).__name__}: {e}") from e


def read_toml(path: str | os.PathLike, what: str) -> dict[str, Any]:
    """The table of a TOML file, read as ``what`` (see :func:`reading`); a
    syntax error is a ConfigError (field "file") naming the file and the line."""
    with reading(path, what):
        with open(path, "rb") as f:
            data = f.read()
        text = data.decode()
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:  # "... (at line L, column C)" or "(at end of document)"
        where = "" if "line" in str(e) else f", line {max(1, len(text.splitlines()))}"
        name = os.fspath(path)
        raise ConfigError("file", name, f"{name}: not valid TOML: {e}{where}") from None
