"""What a sweep's writer promises, checked on every load of its table and of
each checkpoint part: the columns of :mod:`heli.sweep.table` (the metrics of
the core's table, flattened: :func:`heli.sweep.chunks.flatten_metrics`), of
the types heli writes (no extension type: nothing is unpickled), and
outcomes consistent with their numbers:

- ``status`` is "ok", "diverged" or "invalid";
- no metric is infinite (a missing one is NaN);
- a run that did not diverge has no divergence (``t_diverged``,
  ``diverged_value``, ``diverged_bound`` NaN); one that diverged says when;
- an invalid run, refused before it ran, has no metric at all;
- a run that ran (ok or diverged) has no infinite parameter.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .chunks import flatten_metrics

__all__ = ["METRIC_COLUMNS", "STATUSES", "outcomes_problem", "chunk_problem", "arrow_problem",
           "frame_problem"]

#: The metric columns of every sweep, in order.
METRIC_COLUMNS = tuple(flatten_metrics(None))
STATUSES = ("ok", "diverged", "invalid")
_DIVERGENCE = ("t_diverged", "diverged_value", "diverged_bound")


def outcomes_problem(status: Sequence[str], metrics: Mapping[str, np.ndarray]) -> str | None:
    """What is wrong with a table's outcomes (module docstring), or None;
    ``metrics`` maps every metric column to its values, one per run."""
    missing = [c for c in METRIC_COLUMNS if c not in metrics]
    if missing:
        return f"it lacks the metric columns {', '.join(missing[:5])}"
    unknown = sorted(c for c in metrics if c not in METRIC_COLUMNS)
    if unknown:
        return f"it has the metric columns {', '.join(unknown[:5])}, which are not heli's"
    states = np.asarray(status, dtype=object)
    bad = sorted({repr(s) for s in states if s not in STATUSES})
    if bad:
        return f"status holds {', '.join(bad[:5])}, not one of {', '.join(STATUSES)}"
    values = {c: np.asarray(v, dtype=float) for c, v in metrics.items()}
    infinite = [c for c, v in values.items() if np.isinf(v).any()]
    if infinite:
        return f"the metrics {', '.join(infinite[:5])} are infinite"
    diverged, invalid = states == "diverged", states == "invalid"
    told = [c for c in _DIVERGENCE if not np.isnan(values[c][~diverged]).all()]
    if told:
        return f"runs that did not diverge have {', '.join(told)}"
    if np.isnan(values["t_diverged"][diverged]).any():
        return "runs that diverged do not say when (t_diverged)"
    numbers = [c for c, v in values.items() if not np.isnan(v[invalid]).all()]
    return f"invalid runs have the metrics {', '.join(numbers[:5])}" if numbers else None


#: The keys of one run's outcome as :func:`heli.sweep.chunks.run_chunk` returns it.
_OUTCOME_KEYS = ("status", "field", "message", "metrics", "trajectory")


def _what(value: object) -> str:
    name = type(value).__name__
    size = f" of length {len(value)}" if isinstance(value, (list, tuple, dict)) else ""
    return f"{'an' if name[0] in 'aeiouAEIOU' else 'a'} {name}{size}"


def chunk_problem(results: object, n: int, trajectories: bool) -> str | None:
    """What makes ``results`` not the outcomes of a chunk of ``n`` runs as
    :func:`heli.sweep.chunks.run_chunk` returns them (the keys of each, their
    types and the rules of the module docstring), or None."""
    if not isinstance(results, list) or len(results) != n:
        return f"it is {_what(results)}, not a list of {n} run outcomes"
    for k, o in enumerate(results):
        if not isinstance(o, dict) or any(key not in o for key in _OUTCOME_KEYS):
            return f"its item {k} is {_what(o)}, not a run outcome (a dict of {', '.join(_OUTCOME_KEYS)})"
        if not (isinstance(o["metrics"], dict) and isinstance(o["field"], str) and isinstance(o["message"], str)):
            return f"its item {k} has a metrics, field or message of the wrong type"
        wanted = trajectories and o["status"] != "invalid"
        if wanted != isinstance(o["trajectory"], dict) or (wanted and "t" not in o["trajectory"]):
            return f"its item {k} {'lacks its' if wanted else 'has a'} trajectory"
    names = {name for o in results for name in o["metrics"]}
    try:
        metrics = {c: np.array([o["metrics"].get(c, np.nan) for o in results], dtype=float) for c in names}
    except (TypeError, ValueError):
        return "its metrics are not all numbers"
    return outcomes_problem([o["status"] for o in results], metrics)


def arrow_problem(schema) -> str | None:
    """What makes an Arrow schema not one heli writes (an extension type, a
    nested or binary column where a number, a bool or a text belongs;
    ``allow_lists``: the list<double> columns of a checkpoint's
    trajectories), or None."""
    import pyarrow as pa

    for field in schema:
        meta = field.metadata or {}
        if isinstance(field.type, pa.ExtensionType) or any(k.startswith(b"ARROW:extension") for k in meta):
            return f"column {field.name!r} has an extension type, which heli never writes"
        t = field.type
        if pa.types.is_list(t) and pa.types.is_float64(t.value_type) and field.name.startswith("trajectory."):
            continue
        if not (pa.types.is_integer(t) or pa.types.is_floating(t) or pa.types.is_boolean(t)
                or pa.types.is_string(t) or pa.types.is_large_string(t) or pa.types.is_null(t)):
            return f"column {field.name!r} is {t}, not a number, a bool or a text"
    return None


def frame_problem(frame) -> str | None:
    """What is wrong with a DataFrame of sweep results (its columns, its run
    index and its outcomes), or None."""
    from .table import ATTR

    missing = [c for c in ("run", "seed", "status", "field", "message") if c not in frame.columns]
    if missing:
        return f"it lacks the columns {', '.join(missing)}"
    if ATTR not in frame.attrs:
        return f"it has no description ({ATTR!r} in its attributes)"
    run = frame["run"].to_numpy()
    if run.dtype.kind not in "iu" or (run < 0).any() or (np.diff(run) <= 0).any():
        return "its run column is not run indices in increasing order"
    metrics = {c: frame[c].to_numpy(dtype=float, na_value=np.nan) for c in frame.columns
               if c in METRIC_COLUMNS}
    ran = (frame["status"] != "invalid").to_numpy()
    infinite = [c for c in frame.columns if c not in METRIC_COLUMNS and frame[c].dtype.kind == "f"
                and np.isinf(frame[c].to_numpy()[ran]).any()]
    if infinite:  # the scenario rules refuse a non-finite value: only a refused run holds one
        return f"runs that ran have the infinite parameters {', '.join(map(str, infinite[:5]))}"
    return outcomes_problem(frame["status"].tolist(), metrics)
