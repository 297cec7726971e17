"""The claims of Section IV (and their Section V counterparts) as functions of
the measured numbers: each returns a verdict by a rule of :mod:`.rules`, the
numbers it used, and one line for the verdict table. Nothing here is
written by hand about a result; the report only prints what these return."""

from __future__ import annotations

import math

from collections.abc import Callable
from typing import Any

from ..planning.cases import CaseMap
from ..running.store import Entry, Lookup
from .finding import (Claim, Finding, case_label, distinct, fmt, normalised, num, pair,
                      setting_label, shown)
from .rules import (ACCURATE_FRACTION, FAILED_FRACTION, MARGIN, OVERSHOOT_RATIO,
                    PRECISE_FRACTION, QUICK_S, RAIL_V, UNSTABLE_U_RATIO, tally)

__all__ = ["CLAIMS", "audit"]


# -- the observer claims, one verdict per setting ---------------------------------

def _per_setting(get: Lookup, m: CaseMap, test, headers) -> Finding:
    rows, met = [], []
    for e in distinct(get, m.observer):
        ok, cells = test(e)
        met.append(ok)
        rows.append((setting_label(e), *shown(e, cells), "yes" if ok else "no"))
    n = sum(met)
    return Finding(tally(met), f"met in {n} of {len(met)} settings",
                   (*headers, "met"), rows)


def _observer_accurate(get: Lookup, m: CaseMap) -> Finding:
    def test(e: Entry):
        rms = e.metrics.get("observer_rms_pre")
        ok = rms is not None and all(rms[j] < ACCURATE_FRACTION * e.amplitude[j] for j in range(2))
        return ok, (pair(rms[:2] if rms else None),)
    return _per_setting(get, m, test, ("setting", "e1/e2 RMS before Tf (rad)"))


def _observer_recovers(get: Lookup, m: CaseMap) -> Finding:
    def test(e: Entry):
        t = e.measures.recovery_time
        ok = t is not None and t < QUICK_S
        return ok, (pair(e.measures.observer_peak_post), fmt(t),
                    pair(e.measures.observer_rms_settled))
    return _per_setting(get, m, test, ("setting", "peak |e1|/|e2| after Tf (rad)",
                                       "recovery time (s)", "e1/e2 RMS after transient (rad)"))


def _lambda_estimate(get: Lookup, m: CaseMap) -> Finding:
    def test(e: Entry):
        settle, final = e.metrics.get("lambda_settle_time"), e.metrics.get("lambda_hat_final")
        err = None if final is None else abs(final - e.lam) / e.lam
        ok = settle is not None and settle < QUICK_S and err is not None and err < PRECISE_FRACTION
        return ok, (fmt(settle), fmt(final, 4), "n/a" if err is None else f"{err:.2%}")
    return _per_setting(get, m, test, ("setting", "settle time (s)", "lambda_hat final",
                                       "final error"))


# -- the r1 / r2 sweeps -----------------------------------------------------------------

def _scores(e: Entry) -> dict[str, float]:
    """Observer performance as Figs. 3-5 show it (e1, e2 before, at and after
    the fault; lambda_hat), lower is better; inf when undefined."""
    pre = e.metrics.get("observer_rms_pre")
    settle = e.metrics.get("lambda_settle_time")
    recovery = e.measures.recovery_time
    return {
        "e RMS before Tf / amplitude": normalised(pre[:2] if pre else None, e.amplitude),
        "recovery time after Tf (s)": math.inf if recovery is None else recovery,
        "e RMS after the transient / amplitude":
            normalised(e.measures.observer_rms_settled, e.amplitude),
        "lambda_hat settle time (s)": math.inf if settle is None else settle,
    }


def _better(a: float, b: float) -> bool:
    """a clearly lower than b (by MARGIN)."""
    return a < (1 - MARGIN) * b if math.isfinite(a) else False


def _trend(a: float, b: float) -> str:
    if _better(b, a):
        return "better"
    if _better(a, b):
        return "worse"
    return "same"


def _sweep(cases: tuple[str, str, str], note: str = ""):
    def evaluate(get: Lookup, m: CaseMap) -> Finding:
        lo, mid, hi = (get(c) for c in cases)
        s = [_scores(e) for e in (lo, mid, hi)]
        rows, met = [], []
        for name in s[0]:
            v = [x[name] for x in s]
            ok = _better(v[1], v[0]) and _better(v[1], v[2])
            met.append(ok)
            rows.append((name, *(num(e, fmt(x)) for e, x in zip((lo, mid, hi), v)),
                         f"{_trend(v[0], v[1])}, then {_trend(v[1], v[2])}", "yes" if ok else "no"))
        heads = tuple(setting_label(e) for e in (lo, mid, hi))
        summary = "; ".join(f"{r[0].split(' (')[0]}: {r[4]}" for r in rows)
        return Finding(tally(met), summary + (f" ({note})" if note else ""),
                       ("measure", *heads, "low -> middle -> high", "middle best"), rows)
    return evaluate


def _r2_sweep(get: Lookup, m: CaseMap) -> Finding:
    return _sweep(m.r2_sweep)(get, m)


def _r1_sweep(get: Lookup, m: CaseMap) -> Finding:
    return _sweep(m.r1_sweep, m.r1_note)(get, m)


def _best_setting(get: Lookup, m: CaseMap) -> Finding:
    best = get(m.best)
    others = [e for e in distinct(get, m.r2_sweep + m.r1_sweep) if e.run_id != best.run_id]
    sb = _scores(best)
    rows, met = [], []
    for name, v in sb.items():
        rival = min(others, key=lambda e: _scores(e)[name])
        rv = _scores(rival)[name]
        ok = all(_better(v, _scores(e)[name]) for e in others)
        met.append(ok)
        rows.append((name, num(best, fmt(v)),
                     f"{num(rival, fmt(rv))} ({' = '.join(case_label(c) for c in rival.aliases)})",
                     "yes" if ok else "no"))
    n = sum(met)
    return Finding(tally(met), f"best on {n} of {len(met)} measures",
                   ("measure", setting_label(best), "best other setting", "named setting best"), rows)


# -- the controller claims ------------------------------------------------------------

def _proposed_better(get: Lookup, m: CaseMap) -> Finding:
    p, c = (get(k) for k in m.b_pair)
    rows, met = [], []
    for window in ("pre", "post"):
        a: Any = p.metrics.get(f"tracking_rms_{window}")  # None only for a diverged run
        b: Any = c.metrics.get(f"tracking_rms_{window}")
        for j, ch in enumerate(("theta", "psi")):
            if p.diverged:
                ok, d = False, None
            elif c.diverged:
                ok, d = True, None
            else:
                ok, d = a[j] < (1 - MARGIN) * b[j], (b[j] - a[j]) / b[j]
            met.append(ok)
            rows.append((f"{ch} RMS {'before' if window == 'pre' else 'after'} Tf (rad)",
                         num(p, fmt(a[j] if a else None)), num(c, fmt(b[j] if b else None)),
                         "n/a" if d is None else f"{d:+.1%}", "yes" if ok else "no"))
    return Finding(tally(met), f"proposed lower by >= {MARGIN:.0%} in {sum(met)} of 4",
                   ("tracking error", "proposed", "comparison", "comparison - proposed, relative",
                    "proposed better"), rows)


def _comparison_overshoot(get: Lookup, m: CaseMap) -> Finding:
    p, c = (get(k) for k in m.b_pair)
    pu_p = p.metrics.get("peak_u") or p.measures.peak_u_recorded
    pu_c = c.metrics.get("peak_u") or c.measures.peak_u_recorded
    exc_p, exc_c = p.measures.rail_excursions, c.measures.rail_excursions
    over_peak = any(pu_c[j] > OVERSHOOT_RATIO * pu_p[j] for j in range(2))
    over_count = any(exc_c[j] > exc_p[j] for j in range(2))
    urp, urc = p.measures.u_rms_settled, c.measures.u_rms_settled
    unstable = c.diverged or (urp is not None and urc is not None
                              and any(urc[j] > UNSTABLE_U_RATIO * urp[j] for j in range(2)))
    overshoot = over_peak or over_count or c.diverged
    rows = [
        ("peak |u| (V), u1/u2", num(p, pair(pu_p)), num(c, pair(pu_c)), "yes" if over_peak else "no"),
        (f"excursions beyond {RAIL_V:g} V, u1/u2", num(p, pair(exc_p)), num(c, pair(exc_c)),
         "yes" if over_count else "no"),
        ("command RMS after transient (V), u1/u2", num(p, pair(urp)), num(c, pair(urc)),
         "yes" if unstable and not c.diverged else "no"),
        ("diverged", str(p.diverged), str(c.diverged), "yes" if c.diverged else "no"),
    ]
    summary = (f"overshoot: {'yes' if overshoot else 'no'}, instability: {'yes' if unstable else 'no'}"
               f" (peak |u| {num(c, pair(pu_c, 3) + ' V')} vs {num(p, pair(pu_p, 3) + ' V')})")
    return Finding(tally([overshoot, unstable]), summary,
                   ("measure", "proposed", "comparison", "criterion met"), rows)


def _no_compensation_fails(get: Lookup, m: CaseMap) -> Finding:
    p, n = (get(k) for k in m.c_pair)
    tp, tn = p.measures.tracking_rms_settled, n.measures.tracking_rms_settled
    amp = p.amplitude
    fails = n.diverged or (tn is not None and any(tn[j] > FAILED_FRACTION * amp[j] for j in range(2)))
    accurate = tp is not None and all(tp[j] < ACCURATE_FRACTION * amp[j] for j in range(2))
    rows = [
        ("theta/psi RMS after the transient (rad)", num(p, pair(tp)), num(n, pair(tn))),
        ("criterion", f"accurate (< {ACCURATE_FRACTION:.0%} amplitude): {'yes' if accurate else 'no'}",
         f"fails (> {FAILED_FRACTION:.0%} amplitude): {'yes' if fails else 'no'}"),
    ]
    summary = (f"without: {num(n, pair(tn) + ' rad')}, proposed: {num(p, pair(tp) + ' rad')} RMS "
               "after the transient")
    return Finding(tally([fails, accurate]), summary,
                   ("measure", "proposed", "without fault compensation"), rows)


def _observer(m: CaseMap) -> tuple[str, ...]:
    return m.observer


def _sweeps(m: CaseMap) -> tuple[str, ...]:
    return m.r2_sweep + m.r1_sweep


def _b_pair(m: CaseMap) -> tuple[str, ...]:
    return m.b_pair


def _c_pair(m: CaseMap) -> tuple[str, ...]:
    return m.c_pair


#: The networks of the observer claims (W^T S of (26) in the observer (23),
#: learnt by (34)-(35)) and of the controller claims: the proposed controller's
#: W3^T S3 (51)-(53), the comparison's DeltaA_hat = W^T S (66).
_OBS, _BOTH, _CTRL = ("observer",), ("controller", "observer"), ("controller",)

CLAIMS = (
    Claim("observer_accurate",
          "The observer accurately estimates the states before the fault (Figs. 3-5 (a), (b)).",
          f"per setting of the observer cases (IV: Cases 1-3; V: Cases 4-6): e1 and e2 RMS before "
          f"Tf below {ACCURATE_FRACTION:.0%} of the amplitude. Holds: every setting; in part: some; "
          "does not hold: none.",
          _observer_accurate, needs=_observer, networks=_OBS,
          text_v="The observer accurately estimates the states before the fault (Figs. 9-11 (a), (b))."),
    Claim("observer_recovers",
          "After the fault the observer deviates briefly, then quickly re-establishes accurate "
          "estimation (Figs. 3-5 (a), (b)).",
          f"per setting: |e1|, |e2| back within {ACCURATE_FRACTION:.0%} of the amplitude, to the "
          f"end of the run, less than {QUICK_S:g} s after Tf. All / some / none.",
          _observer_recovers, needs=_observer, networks=_OBS,
          text_v="After the fault the observer deviates briefly, then quickly restores accurate "
                 "estimation (Figs. 9-11 (a), (b))."),
    Claim("lambda_estimate",
          "lambda_hat estimates the fault quickly and precisely (Figs. 3(c), 4(c), 5(c)-(d)).",
          f"per setting: lambda_settle_time below {QUICK_S:g} s and |lambda_hat_final - lambda| "
          f"below {PRECISE_FRACTION:.0%} of lambda. All / some / none.",
          _lambda_estimate, needs=_observer, networks=_OBS,
          text_v="lambda_hat identifies the fault rapidly and precisely (Figs. 9(c), 10(c), 11(c)-(d))."),
    Claim("r2_sweep",
          "With r1 fixed, raising r2 first improves, then degrades the observer (Case 1, Fig. 3).",
          f"on each of four measures (e1, e2 RMS before Tf relative to the amplitude; recovery "
          f"time; e1, e2 RMS after the transient relative to the amplitude; lambda_hat settle "
          f"time) the middle r2 is at least {MARGIN:.0%} better than both neighbours. All four: "
          "holds; some: in part; none: does not hold.",
          _r2_sweep, needs=_sweeps, networks=_OBS,
          text_v="With r1 fixed, raising r2 first improves, then degrades the observer (Case 4, Fig. 9)."),
    Claim("r1_sweep",
          "With r2 fixed, raising r1 first improves, then degrades the observer (Case 2, Fig. 4).",
          "as for r2, over the r1 settings (IV: Case 2; V: Case 5).", _r1_sweep,
          needs=_sweeps, networks=_OBS,
          text_v="With r2 fixed, raising r1 first improves, then degrades the observer (Case 5, Fig. 10)."),
    Claim("best_setting", "r1 = 0.8, r2 = 0.01 gives the best observer (Figs. 3, 4).",
          f"on each of the four measures the named setting is at least {MARGIN:.0%} better than "
          "every other setting of the two sweeps. All / some / none.", _best_setting,
          needs=_sweeps, networks=_OBS,
          text_v="r1 = 0.15, r2 = 1e-4 gives the best observer (Figs. 9, 10)."),
    Claim("proposed_better",
          "The proposed controller tracks better than the comparison controller (Fig. 6(a)-(d)).",
          f"theta and psi tracking RMS before and after Tf (4 numbers): proposed at least "
          f"{MARGIN:.0%} lower. All four: holds; some: in part; none: does not hold.",
          _proposed_better, needs=_b_pair, networks=_BOTH,
          text_v="The proposed controller gives improved tracking over the comparison controller "
                 "(Fig. 12)."),
    Claim("comparison_overshoot",
          "The comparison controller shows multiple voltage overshoots and instability "
          "(Fig. 6(e), (f)).",
          f"overshoot (peak |u| > {OVERSHOOT_RATIO:g} x the proposed's, or more excursions beyond "
          f"{RAIL_V:g} V) and instability (diverged, or command RMS after the transient > "
          f"{UNSTABLE_U_RATIO:g} x the proposed's). Both: holds; one: in part; neither: does not hold.",
          _comparison_overshoot, sections=("IV",), needs=_b_pair, networks=_BOTH),
    Claim("no_compensation_fails",
          "Without fault compensation tracking fails after the fault, while the proposed "
          "controller keeps tracking accurately (Fig. 7).",
          f"after the transient: tracking RMS without compensation above {FAILED_FRACTION:.0%} of the "
          f"amplitude on a channel (or diverged), and the proposed's below {ACCURATE_FRACTION:.0%} "
          "on both. Both: holds; one: in part; neither: does not hold.",
          _no_compensation_fails, needs=_c_pair, networks=_CTRL,
          text_v="Without fault compensation tracking fails after the fault, while the proposed "
                 "controller keeps tracking well (Fig. 13)."),
)


def audit(get: Lookup, case_map: CaseMap,
          available: Callable[[str], bool] | None = None) -> dict[str, Finding]:
    """Every claim of ``case_map``'s section, judged on one run set; with
    ``available``, only the claims whose cases it says the set ran."""
    out: dict[str, Finding] = {}
    for claim in CLAIMS:
        if case_map.section not in claim.sections:
            continue
        if available is not None and not all(available(c) for c in claim.needs(case_map)):
            continue
        finding = claim.evaluate(get, case_map)
        finding.claim, finding.section = claim, case_map.section
        out[claim.id] = finding
    return out
