"""The twin against a real Aero 2: does Section V hold on the twin identified
from a real machine (docs/identification.md)? The claim's row over the
Section V controllers on ``aero2_identified_twin``, oracle and measured
form, and the LQR / PID baselines' rows beside them; the identification's
own numbers are :mod:`heli.identify.report`'s."""

from __future__ import annotations

from ..planning.real import IDENTIFIED_SETS
from ..planning.twin import BASELINE_CASES
from ..running.store import Store
from .rules import FAILED_FRACTION
from .twin import claim_finding, label, survives, tracking_text

__all__ = ["CLAIM", "identified_finding"]

#: The claim row's text.
CLAIM = "the Section V controllers work on the twin identified from a real Aero 2"


def identified_finding(store: Store) -> tuple[str, str, list[tuple]]:
    """(verdict, summary, rows) of :data:`CLAIM`, the baselines' rows added
    after the controllers' (not part of the verdict)."""
    verdict, summary, rows = claim_finding(store, IDENTIFIED_SETS)
    for case in BASELINE_CASES:
        run = store.plan.run_of(IDENTIFIED_SETS[0][1], case)
        m = store.metrics[run.id]
        amp = run.scenario.reference.amplitude
        stable, tracks = survives(m, (FAILED_FRACTION * amp[0], FAILED_FRACTION * amp[1]))
        rows.append((label(case, "oracle"), "yes" if stable else "no", "yes" if tracks else "no",
                     tracking_text(m)))
    return verdict, summary, rows
