"""Output paths: names that are safe as file names, and the check that a path
built from one stays inside its output directory."""

from __future__ import annotations

import os
import re
from pathlib import Path

from ..errors import FileError

__all__ = ["SAFE_NAME", "NAME_RULE", "is_safe_name", "inside", "output_directory"]

#: A safe file name: no directory separators, no "..", not hidden, not an option.
SAFE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.,=+-]{0,127}")
NAME_RULE = ("letters, digits and _ . , = + -, starting with a letter, a digit or _, "
             "at most 128 characters")


def is_safe_name(name: str) -> bool:
    """Whether ``name`` matches :data:`SAFE_NAME` (:data:`NAME_RULE`)."""
    return isinstance(name, str) and SAFE_NAME.fullmatch(name) is not None


def inside(directory: str | os.PathLike, name: str | os.PathLike) -> Path:
    """``directory / name``, once checked that it resolves (symbolic links
    followed) to a path strictly inside ``directory``; FileError otherwise."""
    root = Path(directory)
    target = root / name
    real_root, real = root.resolve(), target.resolve()
    if real_root not in real.parents:
        raise FileError(target, f"refusing to write {str(target)!r}: it resolves to {str(real)!r}, "
                        f"which is not inside the output directory {str(real_root)!r}")
    return target


def output_directory(path: str | os.PathLike) -> Path:
    """The directory ``path``, made (with its parents) if it does not exist;
    FileError naming it if something else is there or it cannot be made.
    Called before the work whose outputs go there."""
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise FileError(out, f"output directory {str(out)!r} exists and is not a directory") from None
    except OSError as e:
        raise FileError(out, f"cannot make the output directory {str(out)!r}: {e.strerror or e}") from e
    return out
