"""The report's comparison of the measured-signal form with the oracle one
(docs/measured-signals.md): lambda_hat's settling, tracking before and after
the fault and peak voltage, set against set (:data:`..planning.signals.PAIRS`),
and the lambda x Tf sweep. Every number is read from this run's metrics."""

from __future__ import annotations

from ... import _core
from ...run.result import describe_divergence
from ..judging.finding import NO_NUMBER, case_label, fmt
from ..judging.outcome import Outcome
from ..judging.signals import settles
from ..planning.signals import FAILURES, PAIRS, SWEEP_CASE, SWEEP_LAM, SWEEP_TF, sweep_label
from .tables import markdown_table

__all__ = ["signals_section", "summary_line"]

#: The core's settle band (metrics.rs SETTLE_BAND), for the text.
SETTLE_BAND = _core.SETTLE_BAND


def _mrad(v: list | None) -> str:
    return "n/a" if v is None else " / ".join(f"{1e3 * x:.3g}" for x in v)


def _settle(m: dict, estimated: bool) -> str:
    if m.get("diverged"):
        return describe_divergence(m) or "diverged"
    if not estimated:
        return "not estimated"
    t = m.get("lambda_settle_time")
    return "never" if t is None else f"{t:.2f}"


def _row(o: Outcome, set_name: str, case: str, form: str) -> list[str] | None:
    p = o.store.plan
    if (set_name, case) not in p.index:
        return None
    e = o.store.entry(set_name, case)
    m, sc = e.metrics, e.scenario
    estimated = sc.controller.kind != "no_fault_compensation"
    peak = m.get("peak_u")
    head = [" = ".join(case_label(a) for a in e.aliases), form, " / ".join(f"{x:g}" for x in sc.fault.lam),
            _settle(m, estimated)]
    if e.diverged:  # its description, never its numbers
        return head + [NO_NUMBER] * 4
    return head + [fmt(m.get("lambda_hat_final")), _mrad(m.get("tracking_rms_pre")),
                   _mrad(m.get("tracking_rms_post")),
                   "n/a" if peak is None else " / ".join(f"{x:.0f}" for x in peak)]


_HEADS = ("case", "signals", "lambda", f"lambda_hat settles ({SETTLE_BAND:.0%}), s after Tf",
          "lambda_hat at end", "tracking RMS before Tf, mrad", "after Tf, mrad", "peak |u|, V")


def _pair_table(o: Outcome, oracle: str, measured: str, cases) -> list[str]:
    rows = []
    for case in cases:
        for set_name, form in ((oracle, "oracle"), (measured, "measured")):
            row = _row(o, set_name, case, form)
            if row is not None:
                rows.append(row)
    return markdown_table(_HEADS, rows) if rows else ["(not run)"]


def _distinct(o: Outcome, set_name: str, cases) -> list[str]:
    """The cases of a set that are distinct runs (the first name of each)."""
    seen, out = set(), []
    for c in cases:
        if (set_name, c) in o.store.plan.index:
            rid = o.store.plan.index[(set_name, c)]
            if rid not in seen:
                seen.add(rid)
                out.append(c)
    return out


def _sweep(o: Outcome) -> list[str]:
    p = o.store.plan
    lams = sorted({lam for lam in SWEEP_LAM if any(("sweep_oracle", sweep_label(lam, tf)) in p.index
                                                     for tf in SWEEP_TF)}) or [0.6]
    tfs = [tf for tf in SWEEP_TF if any(("sweep_oracle", sweep_label(lam, tf)) in p.index
                                        for lam in lams)] or [10.0]
    grid: dict[str, list[list[str]]] = {"settle": [], "post": [], "peak": []}
    for lam in lams:
        rows = {k: [f"{lam:g}"] for k in grid}
        for tf in tfs:
            cells: dict[str, list[str]] = {k: [] for k in grid}
            for form in ("oracle", "measured"):
                key = (f"sweep_{form}", sweep_label(lam, tf))
                if key not in p.index:
                    for k in grid:
                        cells[k].append("-")
                    continue
                m = o.store.entry(*key).metrics
                cells["settle"].append(_settle(m, True))
                if m.get("diverged"):  # its description, never its numbers
                    cells["post"].append(_settle(m, True))
                    cells["peak"].append(_settle(m, True))
                    continue
                post = m.get("tracking_rms_post")
                cells["post"].append("n/a" if post is None else f"{1e3 * max(post):.3g}")
                peak = m.get("peak_u")
                cells["peak"].append("n/a" if peak is None else f"{max(peak):.0f}")
            for k in grid:
                rows[k].append(" / ".join(cells[k]))
        for k in grid:
            grid[k].append(rows[k])
    heads = ("lambda", *(f"Tf = {tf:g} s" for tf in tfs))
    return [
        f"On {case_label(SWEEP_CASE)}, each run to Tf + 6 s. Each cell: oracle / measured.", "",
        f"lambda_hat settle time ({SETTLE_BAND:.0%} band), s after Tf:", "",
        *markdown_table(heads, grid["settle"]), "",
        "Tracking RMS after Tf, worse channel, mrad:", "", *markdown_table(heads, grid["post"]), "",
        "Peak |u| (command), worse channel, V:", "", *markdown_table(heads, grid["peak"]), "",
    ]


def summary_line(o: Outcome) -> str:
    """One line for the command's output: where the measured form's lambda_hat settles."""
    lines = []
    for name in ("measured", "measured_input_gain", "section_v_measured"):
        if name in o.store.plan.sets:
            yes, no = settles(o.store, name)
            lines.append(f"{name}: {len(yes)} of {len(yes) + len(no)}")
    return "measured-signal form, lambda_hat settles in: " + ("; ".join(lines) or "not run")


def signals_section(o: Outcome) -> list[str]:
    """The REPORT.md section, as lines."""
    p = o.store.plan
    if "measured" not in p.sets:
        return ["(not run)"]
    yes, no = settles(o.store, "measured")
    lines = [
        "The paper's scheme reads signals that no sensor gives (docs/errata.md). The *measured* form "
        "(`heli.measured`, presets `<case>_measured`) replaces each of them and replaces the fault "
        "law (33) by the filtered-regressor estimator of docs/measured-signals.md, which uses "
        "only y_f, the command and the model. It assumes the model's input gain and nominal dead "
        "zone are right: that is what makes lambda identifiable (§2).", "",
        f"lambda_hat settles in the measured form, as configured, on: {', '.join(yes) or 'none'}"
        + (f"; it does not settle on: {', '.join(no)}." if no else "."),
        "In the measured form r1 and r2 are unused (the regressor law replaces (33)): Cases 1.x "
        "and 2.x are then the same run with different unused keys.", "",
        "Rule: lambda_hat settles when it stays within "
        f"{SETTLE_BAND:.0%} of lambda (the mean of the channels) from some time after Tf to the "
        "end of the run; 'never' means it was outside the band at the end. Tracking RMS is of "
        "x1 - x_d per channel (pitch / yaw); peak |u| is the command before saturation.", "",
    ]
    for oracle, measured, what in PAIRS:
        if measured not in p.sets:
            continue
        v = p.sets[measured]
        cases = _distinct(o, measured, v.cases)
        lines += [f"### {what} (`{oracle}` / `{measured}`, t_end {v.horizon})", "",
                  *_pair_table(o, oracle, measured, cases), ""]
    extra = [s for s in FAILURES if s in p.sets]
    if extra:
        lines += ["### Measured form only: model errors and design options", ""]
        for name in extra:
            v = p.sets[name]
            lines += [f"`{name}`: {v.title}.", "",
                      *_pair_table(o, "-", name, _distinct(o, name, v.cases)), ""]
    if "sweep_oracle" in p.sets:
        lines += ["### lambda x Tf sweep", "", *_sweep(o)]
    return lines

