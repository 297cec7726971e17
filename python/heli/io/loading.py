"""What every public loader shares: a failure while reading a file becomes a
:class:`~heli.errors.FileError` naming the file and what is wrong, a TOML
syntax error a :class:`~heli.errors.ConfigError` naming the file and the
line, and an invalid configuration inside the file a ConfigError that keeps
its field and names the file too.

The rules every loader keeps before it allocates (docs/scenario.md, "Loading
a file"): only a regular file is read (:func:`regular_file`: a FIFO would
block, a device never end), of at most a size its kind allows; TOML and JSON
are nested at most :data:`MAX_DEPTH` levels and hold no integer of more than
:data:`MAX_DIGITS` digits (:func:`plain_problem`), so that no parser recurses
out of its stack and no number costs the interpreter's digit limit."""

from __future__ import annotations

import json
import math
import os
import tokenize
import tomllib
import zipfile
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from ..errors import ConfigError, FileError, HeliError

__all__ = ["READ_ERRORS", "MAX_TEXT_BYTES", "MAX_DEPTH", "MAX_DIGITS", "reading", "read_toml",
           "read_json", "parse_json", "json_problem", "plain_problem", "regular_file"]

#: The largest TOML or JSON file a loader reads, bytes (a scenario with every
#: RBF centre written out is a few tens of kB).
MAX_TEXT_BYTES = 16 * 1024**2
#: The deepest nesting of tables and lists a TOML or JSON document may have
#: (a scenario has 4 levels, a log's header 6).
MAX_DEPTH = 64
#: The most digits an integer of a TOML or JSON document may have (10**400, a
#: number beyond the float range, still reaches the field's own check).
MAX_DIGITS = 1000
_MAX_BITS = math.ceil(MAX_DIGITS * math.log2(10))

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


def plain_problem(data: Any) -> str | None:
    """What breaks the bounds of a parsed document (nesting deeper than
    :data:`MAX_DEPTH`, an integer of more than :data:`MAX_DIGITS` digits),
    naming where, or None. Walked without recursion."""
    stack: list[tuple[Any, str, int]] = [(data, "", 0)]
    while stack:
        node, where, depth = stack.pop()
        if depth > MAX_DEPTH:
            return f"{where or 'the document'} is nested deeper than {MAX_DEPTH} levels"
        if isinstance(node, dict):
            stack.extend((v, f"{where}.{k}" if where else str(k), depth + 1) for k, v in node.items())
        elif isinstance(node, list):
            stack.extend((v, f"{where}[{i}]", depth + 1) for i, v in enumerate(node))
        elif isinstance(node, int) and not isinstance(node, bool) and node.bit_length() > _MAX_BITS:
            return f"{where or 'the document'} is an integer of more than {MAX_DIGITS} digits"
    return None


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_DIGITS:
        raise ValueError(f"an integer of {len(text.lstrip('-'))} digits, more than {MAX_DIGITS}")
    return int(text)


def json_problem(data: str | bytes) -> tuple[Any, str | None]:
    """(value, None) of a JSON document within the bounds of
    :func:`plain_problem`, or (None, what is wrong)."""
    try:
        value = json.loads(data, parse_int=_bounded_int)
    except RecursionError:
        return None, f"it is nested deeper than {MAX_DEPTH} levels"
    except (ValueError, TypeError) as e:  # JSONDecodeError, bad UTF-8, an over-long integer
        return None, f"it is not valid JSON ({e})"
    problem = plain_problem(value)
    return (None, problem) if problem else (value, None)


def parse_json(data: str | bytes, name: str, what: str) -> Any:
    """A JSON document of the file ``name`` (the whole file, or a part such
    as a log's header frame, said by ``what``), within the bounds of
    :func:`plain_problem`; FileError naming the file otherwise."""
    value, problem = json_problem(data)
    if problem is not None:
        raise FileError(name, f"{name!r}: {what}: {problem}")
    return value


def read_json(path: str | os.PathLike, what: str, max_bytes: int = MAX_TEXT_BYTES) -> Any:
    """The JSON document of a file read as ``what`` (:func:`regular_file`, :func:`parse_json`)."""
    name = os.fspath(path)
    regular_file(name, what, max_bytes)
    with reading(name, what), open(name, "rb") as f:
        data = f.read(max_bytes + 1)
    return parse_json(data, name, f"not a {what}")


def read_toml(path: str | os.PathLike, what: str, max_bytes: int = MAX_TEXT_BYTES) -> dict[str, Any]:
    """The table of a TOML file, read as ``what`` (see :func:`reading`): a
    regular file of at most ``max_bytes``; a syntax error is a ConfigError
    (field "file") naming the file and the line, as is a document beyond the
    bounds of :func:`plain_problem` (naming the key)."""
    name = os.fspath(path)
    regular_file(name, what, max_bytes)
    with reading(path, what):
        with open(path, "rb") as f:
            data = f.read(max_bytes + 1)  # the file may have grown since the check
        text = data.decode()
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:  # "... (at line L, column C)" or "(at end of document)"
        where = "" if "line" in str(e) else f", line {max(1, len(text.splitlines()))}"
        raise ConfigError("file", name, f"{name}: not valid TOML: {e}{where}") from None
    except RecursionError:
        raise ConfigError("file", name, f"{name}: not a {what}: it is nested deeper than "
                          f"{MAX_DEPTH} levels") from None
    except ValueError as e:  # an integer over the interpreter's digit limit
        raise ConfigError("file", name, f"{name}: not a {what}: {e}") from None
    problem = plain_problem(table)
    if problem is not None:
        raise ConfigError("file", name, f"{name}: not a {what}: {problem}")
    return table
