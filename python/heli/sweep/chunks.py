"""The unit of work sent to an executor: one chunk of runs, one batch rollout
in the Rust core (``heli._core.run_batch``).

:func:`run_chunk` is a module-level function of plain arguments (JSON
strings) returning plain data (dicts of floats, strings and numpy arrays), so
it pickles by reference into threads, processes, Dask or Ray workers alike.
"""

from __future__ import annotations

import math
from typing import Any

from ..run.result import METRIC_WIDTHS, describe_divergence  # the metric columns, fixed for every sweep

__all__ = ["METRIC_WIDTHS", "flatten_metrics", "run_chunk", "invalid", "outcome"]

# Metrics the table does not repeat: "diverged" is the status column, the
# bound a diverged run broke its "field" column.
_SKIPPED = ("diverged", "diverged_reason")


def _number(value: Any) -> float:
    return math.nan if value is None else float(value)


def flatten_metrics(metrics: dict[str, Any] | None) -> dict[str, float]:
    """A run's metrics as flat ``{column: float}``, missing values as NaN;
    metrics the core adds beyond :data:`METRIC_WIDTHS` are kept by their shape."""
    metrics = metrics or {}
    flat: dict[str, float] = {}
    names = list(METRIC_WIDTHS) + [k for k in metrics if k not in METRIC_WIDTHS and k not in _SKIPPED]
    for name in names:
        value = metrics.get(name)
        width = METRIC_WIDTHS.get(name, len(value) if isinstance(value, (list, tuple)) else 0)
        if width == 0:
            flat[name] = _number(value)
        else:
            values = value if isinstance(value, (list, tuple)) else [None] * width
            for k in range(width):
                flat[f"{name}_{k}"] = _number(values[k]) if k < len(values) else math.nan
    return flat


def outcome(status: str, metrics: dict | None, field: str = "", message: str = "",
            trajectory: dict | None = None) -> dict[str, Any]:
    """One run's outcome as a chunk returns it."""
    return {"status": status, "field": field, "message": message,
            "metrics": flatten_metrics(metrics), "trajectory": trajectory}


def invalid(field: str, message: str) -> dict[str, Any]:
    """The outcome of a run whose configuration was refused before running."""
    return outcome("invalid", None, field, message)


def run_chunk(jsons: list[str], trajectories: bool = False, workers: int | None = None) -> list[dict[str, Any]]:
    """Run the JSON scenarios in one ``run_batch`` call on ``workers`` threads
    (None: every core of this machine); one outcome per scenario, in order:
    ``status`` ("ok", "diverged", "invalid"), ``field`` and ``message`` (empty
    for "ok"), flat ``metrics`` and, when asked, the ``trajectory`` arrays."""
    from .._core import run_batch
    from ..run.simulate import _metrics

    outcomes = []
    for raw in run_batch(list(jsons), trajectories=trajectories, workers=workers):
        status = raw["status"]
        if status == "invalid":
            outcomes.append(invalid(raw.get("field", ""), raw.get("message", "")))
            continue
        metrics = _metrics(raw["metrics"])  # a diverged run's numbers are None (heli.simulate)
        field, message = "", ""
        if status == "diverged":  # the bound it broke, and when
            field = raw["metrics"].get("diverged_reason") or ""
            message = describe_divergence(raw["metrics"]) or ""
        outcomes.append(outcome(status, metrics, field, message, raw.get("trajectory")))
    return outcomes
