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
    time of the step that failed (its sample is not among the ``t``).

    Parameters
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times, s.
    x, x_hat : numpy.ndarray, shape (n, 4)
        The state and its estimate.
    x_d : numpy.ndarray, shape (n, 2)
        The desired angles, rad.
    u, u_applied : numpy.ndarray, shape (n, 2)
        The command and the applied voltage, V.
    lambda_hat : numpy.ndarray, shape (n,)
        The estimated sensor gain.
    tf : float
        The fault time, s.
    lam : float
        The sensor gain lambda_hat estimates.
    t_diverged : float, optional
        When the run diverged, s.

    Returns
    -------
    dict of str to object
        The metrics by name (docs/metrics.md).
    """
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
      ``missed_periods``: periods skipped because the loop was late.

    Parameters
    ----------
    start_error, compute_time, work_time : numpy.ndarray, shape (n,)
        Per period, s: the start-time error, the step's time, the work's time.
    overrun, missed : numpy.ndarray, shape (n,)
        Per period: whether it overran; how many periods were skipped before it.
    rate_hz : float
        The loop's rate, Hz.

    Returns
    -------
    dict of str to object
        ``rate_hz``, ``periods``, the spreads ``period_error``, ``compute``
        and ``work`` (each ``{"p50", "p99", "max"}``, s; None without periods), ``overruns``,
        ``missed_periods``.
    """
    return {
        "rate_hz": float(rate_hz), "periods": int(len(start_error)),
        "period_error": _spread(np.asarray(start_error, float)),
        "compute": _spread(np.asarray(compute_time, float)),
        "work": _spread(np.asarray(work_time, float)),
        "overruns": int(np.sum(overrun)), "missed_periods": int(np.sum(missed)),
    }
