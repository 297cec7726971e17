"""Names heli has replaced: a warning that names the replacement."""

from __future__ import annotations

import warnings

__all__ = ["renamed"]


def renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that ``old`` is deprecated in favour of ``new``.

    Parameters
    ----------
    old : str
        The deprecated spelling, as a user writes it (``"heli.config.Controller"``).
    new : str
        What to write instead.
    stacklevel : int, optional
        Passed to :func:`warnings.warn`: 3 points at the caller of the
        function that calls this one (a module's ``__getattr__``).
    """
    warnings.warn(f"{old} is deprecated: use {new}", DeprecationWarning, stacklevel=stacklevel)
