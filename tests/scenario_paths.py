"""Walking a scenario's plain dict by dotted paths: what the fuzz test
(tests/test_fuzz.py) and the probe (tools/probe/config.py) both draw overrides
from. Not a test module."""

from __future__ import annotations

from typing import Any

__all__ = ["leaves", "get", "near"]


def leaves(d: dict, prefix: str = "") -> list[str]:
    """The dotted paths of every non-table value of ``d``."""
    out = []
    for k, v in d.items():
        path = f"{prefix}{k}"
        out += leaves(v, path + ".") if isinstance(v, dict) else [path]
    return out


def get(d: dict, path: str) -> Any:
    """The value at a dotted path."""
    for key in path.split("."):
        d = d[key]
    return d


def near(value: Any, factor: float) -> Any:
    """A plausible value: the current one scaled (numbers, lists of numbers);
    anything else unchanged."""
    if isinstance(value, bool) or not isinstance(value, (int, float, list)):
        return value
    if isinstance(value, list):
        return [near(v, factor) for v in value]
    return type(value)(value * factor) if isinstance(value, float) else max(0, round(value * factor))
