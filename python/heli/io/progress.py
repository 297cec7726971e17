"""The progress bars of long commands (sweeps, the reproduction): a
``tqdm.auto`` bar on stderr, shown only when asked (``-v`` on the command
line, ``progress=True`` in Python); never by default, so that a log or a
notebook cell holds only what it was asked for."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from ..errors import ConfigError

__all__ = ["progress", "wanted"]


def wanted(name: str, value: object) -> bool:
    """Whether a ``progress`` argument asks for a bar: True or False (None,
    the old default, is False); anything else is a ConfigError."""
    if value is None or isinstance(value, bool):
        return bool(value)
    raise ConfigError(name, value, f"{name} must be True or False, got {value!r}")


@contextmanager
def progress(total: int, desc: str, unit: str, enabled: bool | None = False,
             leave: bool = True) -> Iterator[Callable[[int], None]]:
    """``update(k)`` of a tqdm bar of ``total`` items on stderr when
    ``enabled``, else a function that does nothing (tqdm is imported only
    when a bar is shown: ``tqdm.auto`` may load the notebook widgets)."""
    if not enabled:
        yield lambda k: None
        return
    from tqdm.auto import tqdm

    with tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=leave) as bar:
        yield bar.update
