"""REPORT.md's section on the LQR / PID comparison (docs/baselines.md): the
claim of :mod:`..judging.lqr_pid` per run set, its rule and the numbers."""

from __future__ import annotations

from ..judging.lqr_pid import CLAIM, RULE, baseline_findings
from ..judging.outcome import Outcome
from ..planning.lqr_pid import SETS
from .tables import markdown_table

__all__ = ["baselines_section"]


def baselines_section(o: Outcome) -> list[str]:
    """The report's section: the claim per run set, its rule, the numbers."""
    findings = baseline_findings(o.store)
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
