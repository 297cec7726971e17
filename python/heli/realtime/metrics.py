"""Metrics of a logged run, by the core's own accumulator
(``heli._core.metrics_of``, crates/heli_core/src/metrics.rs), and the loop's
timing statistics."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from ..run.simulate import _metrics as null_if_diverged

__all__ = ["run_metrics", "null_if_diverged", "timing_stats"]


def run_metrics(t: np.ndarray, x: np.ndarray, x_hat: np.ndarray, x_d: np.ndarray, u: np.ndarray,
                u_applied: np.ndarray, lambda_hat: np.ndarray, *, tf: float, lam: float,
                t_diverged: float | None = None) -> dict[str, Any]:
    """The metrics of ``heli.Simulator.metrics()`` for samples ``t`` (n,), with
    the same definitions (computed by the same Rust code): ``lam`` is the
    scalar lambda_hat estimates (mean of ``fault.lam``), ``t_diverged`` the
    time of the step that failed (its sample is not among the ``t``)."""
    t, x, x_hat, x_d, u, u_applied, lambda_hat = (np.ascontiguousarray(a, dtype=float)
                                                  for a in (t, x, x_hat, x_d, u, u_applied, lambda_hat))
    return _core.metrics_of(t, x, x_hat, x_d, u, u_applied, lambda_hat, float(tf), float(lam), t_diverged)


def _spread(v: np.ndarray) -> dict[str, float | None]:
    if v.size == 0:
        return {"p50": None, "p99": None, "max": None}
    p50, p99 = np.percentile(v, [50, 99])
    return {"p50": float(p50), "p99": float(p99), "max": float(v.max())}


def timing_stats(start_error: np.ndarray, compute_time: np.ndarray, work_time: np.ndarray,
                 overrun: np.ndarray, missed: np.ndarray, rate_hz: float) -> dict[str, Any]:
    """Timing of the periods that ran, in seconds:

    - ``period_error``: each period's start-time error, its start minus its
      scheduled instant (the deadline; with a hardware clock, the sample
      instant on the host's clock, anchored at the first sample);
    - ``compute``: the controller step alone; ``work``: from the period's start
      to the end of the write (read, guards, step, write);
    - ``overruns``: periods whose work ran past the next period's start;
      ``missed_periods``: periods skipped because the loop was late."""
    return {
        "rate_hz": float(rate_hz), "periods": int(len(start_error)),
        "period_error": _spread(np.asarray(start_error, float)),
        "compute": _spread(np.asarray(compute_time, float)),
        "work": _spread(np.asarray(work_time, float)),
        "overruns": int(np.sum(overrun)), "missed_periods": int(np.sum(missed)),
    }
