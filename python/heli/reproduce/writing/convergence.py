"""REPORT.md's section on the order check (:mod:`..judging.convergence`): the
rule, the result, the low orders with their notes, and every row."""

from __future__ import annotations

from ..judging.convergence import EXCLUDED, GRID_SUFFIX, show_order
from ..judging.finding import fmt
from ..judging.outcome import Outcome
from ..judging.rules import MIN_ORDER, ROUND_OFF, ROUND_OFF_ABS
from ..planning.convergence import CONVERGENCE_CASES, ORDER_STEPS
from .tables import markdown_table

__all__ = ["convergence_section"]


def convergence_section(o: Outcome) -> list[str]:
    """REPORT.md's section on the order check, as lines."""
    rows = o.convergence
    judged = [r for r in rows if r.status not in EXCLUDED]
    low = [r for r in judged if not r.passed]
    # A record-grid row whose core twin is listed is in that row's note.
    listed = {(r.case, r.metric + GRID_SUFFIX) for r in low}
    shown_low = [r for r in low if (r.case, r.metric) not in listed]
    dts = ", ".join(f"{f:g} dt" for f in ORDER_STEPS)
    lines = [f"Rule: each metric of {', '.join(CONVERGENCE_CASES)} at {dts} (dt = `simulation.dt`, "
             "the same horizon), observed order p = log2(|m(2 dt) - m(dt)| / |m(dt) - m(dt / 2)|), "
             f"at least {MIN_ORDER:g} (RK4 is fourth order). Differences below {ROUND_OFF:g} of the "
             f"value, or below {ROUND_OFF_ABS:g} in its unit, are round-off and count as converged. "
             "A metric below the rule is judged again on dt, "
             "dt / 2, dt / 4: if it meets the rule there, its status is \"from dt\" (2 dt is outside "
             "the asymptotic range; dt, the presets' step, inside). Excluded, with the reason:", "",
             *(f"- {k}: {v}." for k, v in EXCLUDED.items()), "",
             "Rows marked (record grid) recompute an RMS metric on the recorded samples, the same "
             "instants at every step, to tell the integration from the core's per-step sum.", "",
             f"Result: **{'PASS' if not low else 'FAIL'}**: {len(judged) - len(low)} of {len(judged)} "
             f"judged numbers meet the rule; {len(rows) - len(judged)} excluded.", ""]
    if low:
        lines.append(f"Observed order below {MIN_ORDER:g} (or not defined at every step):")
        lines += [f"- {r.case} {r.metric}: p = {show_order(r.order)}" + (f"; {r.note}" if r.note else "") for r in shown_low]
        lines += ["", "What lowers an order here (the actuator's corners, located or not, and the crossings "
                  "that the runs at each dt locate differently) and the low rows known on the presets: "
                  "docs/model.md, \"Integration events\", and docs/reproduce.md, \"Convergence: the order check\".", ""]
    lines += markdown_table(
        ("case", "metric", "at 2 dt", "at dt", "at dt / 2", "at dt / 4", "p", "status", "note"),
        [(r.case, r.metric + (f" ({r.unit})" if r.unit else ""), *(fmt(v, 6) for v in r.values), show_order(r.order),
          r.status if r.passed else f"**{r.status}**", r.note) for r in rows])
    return lines
