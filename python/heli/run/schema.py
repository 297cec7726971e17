"""What a result's writer promises, checked on every load: the metrics of the
core's table (:data:`heli.run.units.METRIC_TABLE`), each of its kind and
width, and an outcome consistent with them and with the trajectories.

- a ``number`` metric is None or a finite number, or a list of as many of
  them as the table has components; a ``flag`` is a bool, a ``text`` None or
  a string, an ``outcome`` None or a finite number;
- a run that did not diverge has no divergence (``t_diverged``,
  ``diverged_reason``, ``diverged_value``, ``diverged_bound`` all None);
- a run that diverged says when and why (``t_diverged`` a number, the reason
  a non-empty string), and its numeric metrics are None;
- every trajectory is finite: a diverged run keeps its samples up to the last
  sane one, and nothing else produces NaN or infinity.

A file breaking one of these was not written by heli as it stands (or was
altered): it is refused, never loaded as a valid run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .units import METRIC_TABLE

__all__ = ["metrics_problem", "trajectory_problem"]

_KINDS: dict[str, tuple[str, int]] = {e["name"]: (e["kind"], len(e["components"])) for e in METRIC_TABLE}
#: The metrics that describe a divergence (None for a run that did not diverge).
_DIVERGENCE = ("t_diverged", "diverged_reason", "diverged_value", "diverged_bound")


def _finite(v: Any) -> bool:
    """A finite number a float holds (an int of 400 digits is not one)."""
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:
        return False


def _kind_problem(name: str, value: Any) -> str | None:
    kind, width = _KINDS[name]
    if kind == "flag":
        ok = isinstance(value, bool)
    elif kind == "text":
        ok = value is None or isinstance(value, str)
    elif kind == "outcome" or width == 0:
        ok = value is None or _finite(value)
    else:
        ok = value is None or (isinstance(value, list) and len(value) == width
                               and all(v is None or _finite(v) for v in value))
    if ok:
        return None
    want = {"flag": "true or false", "text": "a string or null",
            "outcome": "a finite number or null"}.get(kind) or (
        "a finite number or null" if width == 0 else f"a list of {width} finite numbers or nulls")
    return f"metric {name} is {value!r}, expected {want}"


def metrics_problem(metrics: Mapping[str, Any]) -> str | None:
    """What is wrong with a result's metrics (see the module docstring), or None."""
    missing = [n for n in _KINDS if n not in metrics]
    if missing:
        return f"its metrics lack {', '.join(missing)}"
    unknown = sorted(str(n) for n in metrics if n not in _KINDS)
    if unknown:
        return f"its metrics hold {', '.join(unknown)}, which are not heli's"
    for name, value in metrics.items():
        problem = _kind_problem(name, value)
        if problem:
            return problem
    if not metrics["diverged"]:
        told = [n for n in _DIVERGENCE if metrics[n] is not None]
        return f"it did not diverge but has {', '.join(told)}" if told else None
    if not (_finite(metrics["t_diverged"]) and metrics["diverged_reason"]):
        return "it diverged but does not say when (t_diverged) and why (diverged_reason)"
    numbers = [n for n, (kind, _) in _KINDS.items() if kind == "number" and metrics[n] is not None]
    return f"it diverged but has the numbers {', '.join(numbers)}" if numbers else None


def trajectory_problem(name: str, a: np.ndarray) -> str | None:
    """What is wrong with the values of a (well-shaped) trajectory, or None."""
    if not a.size or np.isfinite(a).all():
        return None
    return f"{name} is all NaN" if np.isnan(a).all() else f"{name} holds non-finite values"
