"""The identification of the shipped recording of a real Aero 2
(docs/identification.md), run beside the plan's simulations: the fit, the
hold-out (fitted on the first 30 s), the 4 V recording's check of the rotor,
and Quanser's set on the same run (:func:`heli.identify.report.shipped_report`)."""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor

from ...identify import fit
from ...identify.report import shipped_report

__all__ = ["start_identification"]


def _identify():
    return shipped_report(fit)


def start_identification(pool: ThreadPoolExecutor) -> Future:
    """The identification, started on ``pool`` (its least squares runs in
    Python, its simulations in the core with the interpreter lock released)."""
    return pool.submit(_identify)
