"""The claim "the proposed controller tracks better after the fault than a
tuned LQR / PID" (docs/baselines.md), judged by a rule of :mod:`.rules` on
each LQR / PID run set of the plan (:mod:`..planning.lqr_pid`). The
baselines trust y_f, so after the fault they track x_d / lambda; the
finding's table shows that error beside theirs."""

from __future__ import annotations

import math

from ..planning.lqr_pid import BASELINES, SETS
from ..running.store import Entry, Store
from .finding import Finding, case_label, num, pair
from .rules import MARGIN, QUICK_S, tally

__all__ = ["CLAIM", "RULE", "baseline_findings"]

CLAIM = ("The proposed controller tracks better after the fault than a tuned LQR / PID "
         "(beyond the paper).")
RULE = (f"theta and psi tracking RMS from Tf + {QUICK_S:g} s to the end (after the transient): "
        f"the proposed controller's at least {MARGIN:.0%} lower than each baseline's (2 baselines x "
        "2 channels). All four: holds; some: in part; none: does not hold.")


def _faulty_track(e: Entry) -> list[float]:
    """The settled tracking RMS of a controller that tracks x_d / lambda
    exactly: ``|1/lambda - 1| A / sqrt(2)`` per channel (a sine of amplitude A)."""
    sc = e.scenario
    return [abs(1.0 / lam - 1.0) * a / math.sqrt(2.0) for lam, a in zip(sc.fault.lam, sc.reference.amplitude)]


def _finding(store: Store, set_name: str) -> Finding:
    _, proposed, prefixes, _ = SETS[set_name]
    get = store.lookup(set_name)
    p = get(proposed)
    tp = p.measures.tracking_rms_settled
    rows, met = [], []
    for kind in BASELINES:
        b = get(f"{prefixes[0]}_{kind}")
        tb = b.measures.tracking_rms_settled
        pre_b, pre_p = b.metrics.get("tracking_rms_pre"), p.metrics.get("tracking_rms_pre")
        for j, ch in enumerate(("theta", "psi")):
            if p.diverged or tp is None:
                ok, d = False, None
            elif b.diverged or tb is None:
                ok, d = True, None
            else:
                ok, d = tp[j] < (1 - MARGIN) * tb[j], (tb[j] - tp[j]) / tb[j]
            met.append(ok)
            rows.append((" = ".join(case_label(a) for a in b.aliases), ch,
                         num(p, f"{tp[j]:.3g}" if tp else "n/a"), num(b, f"{tb[j]:.3g}" if tb else "n/a"),
                         f"{_faulty_track(b)[j]:.3g}",
                         num(p, f"{pre_p[j]:.3g}" if pre_p else "n/a"),
                         num(b, f"{pre_b[j]:.3g}" if pre_b else "n/a"),
                         "n/a" if d is None else f"{d:+.1%}", "yes" if ok else "no"))
    return Finding(tally(met), f"proposed lower by >= {MARGIN:.0%} in {sum(met)} of {len(met)} "
                   f"(proposed {num(p, pair(tp))} rad after the transient)",
                   ("baseline", "channel", "proposed, after (rad)", "baseline, after (rad)",
                    "x_d/lambda tracked exactly, over whole periods (rad)", "proposed, before Tf (rad)",
                    "baseline, before Tf (rad)", "baseline - proposed, relative (after)",
                    "proposed better"), rows)


def baseline_findings(store: Store) -> dict[str, Finding]:
    """The claim on each LQR / PID run set this run made."""
    return {name: _finding(store, name) for name in SETS if name in store.plan.sets}
