"""The baselines in ``heli reproduce`` (docs/baselines.md): the run sets that
run the Section IV Case B / C settings and the Section V settings (55 nodes,
lambda = 0.7, +-24 V, the controller sampled at 500 Hz) with the proposed
controller, the LQR and the PID, and the claim "the proposed controller
tracks better after the fault than a tuned LQR / PID", judged by a rule of
:mod:`.rules` on this run's numbers. The baselines trust y_f, so after the
fault they track x_d / lambda; the table shows that error beside theirs."""

from __future__ import annotations

import math

from .audit import Entry, Finding, case_label, num, pair
from .cases import Variant
from .outcome import Outcome
from .rules import MARGIN, QUICK_S, tally
from .tables import markdown_table


__all__ = ["BASELINES", "SETS", "baseline_variants", "baseline_findings", "baselines_section",
           "CLAIM", "RULE"]

#: The baseline kinds, as ``controller.kind`` names them.
BASELINES = ("lqr", "pid")
#: Section V's sampled controller: 500 Hz, zero-order hold (the sampled_500 variant).
_SAMPLED_500 = {"simulation.mode": "sampled", "simulation.sample_rate": 500.0,
                "simulation.record_dt": 2e-3}
#: run set -> (title, the proposed controller's case, the cases of each
#: baseline, overrides). Cases B and C share their settings in each section
#: (only the paper's second controller differs), so their baseline runs are one.
SETS = {
    "baselines": ("Section IV Case B / C settings: proposed, LQR and PID", "case_b_proposed",
                  ("case_b", "case_c"), {}),
    "baselines_v": ("Section V settings, simulated, controller sampled at 500 Hz: proposed, "
                    "LQR and PID", "exp_b_proposed", ("exp_b", "exp_c"), _SAMPLED_500),
}

CLAIM = ("The proposed controller tracks better after the fault than a tuned LQR / PID "
         "(beyond the paper).")
RULE = (f"theta and psi tracking RMS from Tf + {QUICK_S:g} s to the end (after the transient): "
        f"the proposed controller's at least {MARGIN:.0%} lower than each baseline's (2 baselines x "
        "2 channels). All four: holds; some: in part; none: does not hold.")


def baseline_variants() -> tuple[Variant, ...]:
    """The run sets of :data:`SETS` at the full horizon (``--quick`` shortens them)."""
    out = []
    for name, (title, proposed, prefixes, overrides) in SETS.items():
        cases = (proposed, *(f"{p}_{k}" for p in prefixes for k in BASELINES))
        out.append(Variant(name, title, overrides, "baselines", "full", cases=cases))
    return tuple(out)


def _faulty_track(e: Entry) -> list[float]:
    """The settled tracking RMS of a controller that tracks x_d / lambda
    exactly: ``|1/lambda - 1| A / sqrt(2)`` per channel (a sine of amplitude A)."""
    sc = e.scenario
    return [abs(1.0 / lam - 1.0) * a / math.sqrt(2.0) for lam, a in zip(sc.fault.lam, sc.reference.amplitude)]


def _finding(o: Outcome, set_name: str) -> Finding:
    _, proposed, prefixes, _ = SETS[set_name]
    get = o.store.lookup(set_name)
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


def baseline_findings(o: Outcome) -> dict[str, Finding]:
    """The claim on each baseline run set this run made."""
    return {name: _finding(o, name) for name in SETS if name in o.store.plan.sets}


def baselines_section(o: Outcome) -> list[str]:
    """The report's section: the claim per run set, its rule, the numbers."""
    findings = baseline_findings(o)
    if not findings:
        return ["Not run."]
    sets = o.store.plan.sets
    lines = [
        "The baselines a user of the machine would pick (docs/baselines.md): LQR state feedback "
        "with integral action and a decoupled PID, designed with python-control on the model's "
        "linearisation at level hover (gains stored in the scenario), run under the same fault "
        "and dead zone. They use y_f and the command only and do not estimate the fault, so "
        "after Tf they track x_d / lambda: the column 'x_d/lambda tracked exactly' is that "
        "error.", "",
        f"Rule: {RULE}", "",
        *markdown_table(("claim", "run set", "verdict", "measured"),
                        [(CLAIM, f"`{n}`: {sets[n].title}", f"**{f.verdict}**", f.summary)
                         for n, f in findings.items()]), ""]
    for name, f in findings.items():
        t_end = o.store.plan.run_of(name, SETS[name][1]).scenario.simulation.t_end
        lines += [f"`{name}` ({t_end:g} s):", "", *markdown_table(f.headers, f.rows), ""]
    return lines
