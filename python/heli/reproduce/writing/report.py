"""REPORT.md: the claims audit, written only from the findings, the design
space, the order check and the timings of one ``heli reproduce`` run."""

from __future__ import annotations

import os

from ... import __version__
from ...io.atomic import atomic_open
from ...run.networks import inert_by_construction
from ..judging.claims import CLAIMS
from ..judging.finding import Finding
from ..judging.inert import claim_flags
from ..judging.outcome import Outcome
from ..judging.rules import ACCURATE_FRACTION, THRESHOLDS
from ..planning.cases import SECTION_IV_MAP, SECTION_V_MAP, CaseMap
from ..planning.plan import SHORT_AFTER_TF
from .convergence import convergence_section
from .design import FIGURE as DESIGN_FIGURE, design_column, design_section
from .figures import FIGURES
from .lqr_pid import baselines_section
from .machine import machine_section
from .signals import signals_section
from .tables import markdown_table
from .timing import timing_section
from .real import FIGURE as REAL_FIGURE, real_section
from .twin import FIGURE as TWIN_FIGURE, twin_section
from .wind import FIGURE as WIND_FIGURE, wind_rows, wind_section


__all__ = ["write_report"]


def _amplitude(o: Outcome, fraction: float = 1.0) -> str:
    amp = o.store.plan.run_of("main", "case_b_proposed").scenario.reference.amplitude
    return ", ".join(f"{fraction * a:.3g}" for a in amp)


def _sets(o: Outcome, kind: str) -> list[str]:
    return [n for n, v in o.store.plan.sets.items() if v.kind == kind and n in o.findings]


def _flips(o: Outcome, claim: str, names: list[str], reference: str) -> str:
    ref = o.findings.get(reference, {}).get(claim)
    if ref is None or not names:
        return "not run"
    changed = [f"{n}: {ref.verdict} -> {o.findings[n][claim].verdict}" for n in names
               if o.findings[n][claim].verdict != ref.verdict]
    return "; ".join(changed) if changed else f"none of {len(names)}"


def _horizons(o: Outcome, set_name: str) -> str:
    p = o.store.plan
    ends = sorted({p.run_of(set_name, c).scenario.simulation.t_end for c in p.cases(set_name)})
    return " / ".join(f"{t:g}" for t in ends) + " s"


def _inert(o: Outcome, set_name: str, claim_id: str, case_map: CaseMap = SECTION_IV_MAP) -> str:
    claim = next(c for c in CLAIMS if c.id == claim_id)
    return claim_flags(o.store.lookup(set_name), case_map, claim) or "none"


def _verdicts(o: Outcome) -> list[str]:
    main = o.findings["main"]
    hardware, readings = _sets(o, "hardware"), _sets(o, "reading")
    short = "short" in o.findings
    rows = []
    for k, claim in enumerate(c for c in CLAIMS if c.id in main):
        f = main[claim.id]
        note = ""
        if short and o.findings["short"][claim.id].verdict != f.verdict:
            note = f" (short horizon: {o.findings['short'][claim.id].verdict})"
        rows.append((k + 1, claim.text, f"**{f.verdict}**{note}", f.summary,
                     _flips(o, claim.id, hardware, "main"),
                     _flips(o, claim.id, readings, "short" if short else "main"),
                     design_column(o, claim.id), _inert(o, "main", claim.id)))
    return markdown_table(("#", "claim (Section IV)", "verdict", "measured",
                           "changed by a hardware variant", "changed by another reading",
                           "design space", "inert networks (share < 1 %)"), rows)


def _matrix(o: Outcome) -> list[str]:
    names = [n for n in o.findings]
    p = o.store.plan
    heads = ["claim"] + [f"{n} ({_horizons(o, n)})" for n in names]
    rows = [[c.id] + [o.findings[n][c.id].verdict for n in names] for c in CLAIMS
            if c.id in o.findings["main"]]
    lines = markdown_table(heads, rows)
    lines += ["", *(f"- `{n}`: {p.sets[n].title}" + (f"; changes: {p.sets[n].choice}"
                                                     if p.sets[n].choice else "")
                    + (f"; overrides `{p.sets[n].overrides}`" if p.sets[n].overrides else "")
                    for n in names)]
    return lines


def _claim_sections(o: Outcome, findings: dict[str, Finding], others: bool) -> list[str]:
    lines: list[str] = []
    for k, claim in enumerate(c for c in CLAIMS if c.id in findings):
        f = findings[claim.id]
        set_name, case_map = ("main", SECTION_IV_MAP) if f.section == "IV" else ("section_v", SECTION_V_MAP)
        inert = claim_flags(o.store.lookup(set_name), case_map, claim)
        lines += [f"### {k + 1}. {f.text}", "", f"Rule: {claim.rule}", "",
                  f"Verdict: **{f.verdict}** ({f.summary})."
                  + (f" Inert: {inert}; the verdict says nothing about that network." if inert else ""),
                  "", *markdown_table(f.headers, f.rows), ""]
        if claim.id == "comparison_overshoot":
            lines += _peak_caveat(o)
        if others:
            rows = [(n, _horizons(o, n), o.findings[n][claim.id].verdict, o.findings[n][claim.id].summary,
                     _inert(o, n, claim.id)) for n in o.findings if n != "main"]
            if rows:
                lines += ["Under the other run sets:", "",
                          *markdown_table(("run set", "horizon", "verdict", "measured",
                                           "inert networks"), rows), ""]
    return lines


def _peak_caveat(o: Outcome) -> list[str]:
    """How far the peak |u| moves with the step, beside the rule that compares peaks."""
    peaks = [r for r in o.convergence if r.metric.startswith("peak_u[") and None not in r.values]
    if not peaks:
        return []
    change = lambda r: abs(r.values[2] - r.values[1]) / abs(r.values[2])  # noqa: E731
    worst = max(peaks, key=change)
    spikes = sum(r.status == "spike" for r in peaks)
    return [f"Order check of peak |u|: up to {change(worst):.1%} change from dt to dt / 2 "
            f"({worst.case} {worst.metric}); {spikes} of {len(peaks)} peaks are set by a spike "
            "narrower than the record interval. A peak ratio closer to 1 than that change is not "
            "resolved by this step.", ""]


def _inert_by_construction(o: Outcome) -> list[str]:
    """The networks inert by construction in ``main``, said once here (a run
    of heli.simulate does not warn of them: no setting would change it)."""
    p = o.store.plan
    expected = sorted({n for (s, _), rid in p.index.items() if s == "main"
                       for n in inert_by_construction(p.runs[rid].scenario)})
    if not expected:
        return []
    return [f"The {' and '.join(expected)} network{'s are' if len(expected) > 1 else ' is'} inert by "
            "construction in Section IV: there the model is the plant (no Delta A, no wind, the dead zone's "
            "true output in (22)-(23)), so (34)-(35) have nothing to learn (docs/networks.md). The "
            "verdicts below say nothing about it; heli.simulate does not warn of it.", ""]


def _section_iv(o: Outcome) -> list[str]:
    """The head of the report and Section IV: the verdicts, the rules, every
    verdict in every run set, and claim by claim on ``main``."""
    quick = (["> **--quick run**: horizons of 3 s (fault at 0.15 Tf), fewer variants. The "
              "verdicts below are for CI, not for reading against the paper.", ""]
             if o.store.plan.quick else [])
    ref = "short" if "short" in o.findings else "main"
    short = (f"to {SHORT_AFTER_TF:g} s after Tf" if ref == "short" else "at the same horizon")
    return [
        "# heli reproduce: claims audit of Section IV", "",
        f"Written by `heli reproduce` (heli {__version__}) from the numbers of this run; nothing "
        "here about a result is written by hand. The paper gives figures, not numbers: each "
        "claim of its text is tested against a threshold stated below, not against a published "
        "value. All results are simulations.", "", *quick,
        "## Verdicts", "",
        f"`main` is Section IV as configured ({_horizons(o, 'main')}). The hardware variants run "
        "the same horizon and are compared with `main`; the other readings of the paper's open "
        f"choices run {short} and are compared with `{ref}`, the configured run at that horizon"
        + (" (the first part of a run does not depend on its length: a short run is the start "
           "of the full one)." if ref == "short" else "."), "",
        *_verdicts(o), "",
        *_inert_by_construction(o),
        "## Rules and thresholds", "",
        "A claim that is judged per setting or per measure holds when every setting (measure) "
        "meets it, holds in part when some do, and does not hold when none do.", "",
        *markdown_table(("term", "threshold", "why"), THRESHOLDS), "",
        f"Here the reference amplitude is {_amplitude(o)} rad (pitch, yaw), so 'accurate' is "
        f"an error below {_amplitude(o, ACCURATE_FRACTION)} rad.", "",
        "## Verdict of every claim in every run set", "", *_matrix(o), "",
        "## Claim by claim (`main`)", "", *_claim_sections(o, o.findings["main"], True)]


def _section_v(o: Outcome) -> list[str]:
    """The Section V settings, simulated: the verdict table (the wind's row too), claim by claim."""
    return [
        "## Section V settings, SIMULATED (not hardware data)", "",
        "The experiment's settings (55 nodes, lambda = 0.7, the V.B gains, +-24 V, plant = "
        "Quanser's identified Aero 2, model = the paper's set, no wind) run as simulations. The "
        "same rules, with Section V's cases (Case 4: r2 sweep; Case 5: r1 sweep; named best "
        "r1 = 0.15, r2 = 1e-4). These are not the paper's hardware data.", "",
        *markdown_table(("claim", "verdict", "measured", "inert networks (share < 1 %)"),
                [(f.text, f.verdict, f.summary, _inert(o, "section_v", claim_id, SECTION_V_MAP))
                 for claim_id, f in o.findings_v.items()] + wind_rows(o)), "",
        *_claim_sections(o, o.findings_v, False)]


def _beyond(o: Outcome) -> list[str]:
    """The sections of each topic beyond the paper's claims, the order check and the time."""
    return [
        "## Baselines: LQR and PID under the same fault and dead zone (beyond the paper)", "",
        *baselines_section(o), "",
        "## Wind disturbance (Section V), SIMULATED", "", *wind_section(o), "",
        "## Measured signals against the oracle (beyond the paper)", "", *signals_section(o), "",
        "## The twin: Section V on an Aero 2 with its rotor lag (beyond the paper)", "",
        *twin_section(o), "",
        "## The twin against a real Aero 2 (beyond the paper)", "", *real_section(o), "",
        "## What works on the machine (beyond the paper)", "", *machine_section(o.store), "",
        "## Design space of the unstated options", "", *design_section(o), "",
        "## Convergence: the order check", "", *convergence_section(o), "",
        "## Runs and time", "", *timing_section(o), ""]


def _files(o: Outcome) -> list[str]:
    """How to regenerate a figure, and every file of the run."""
    return [
        "## Regenerating a figure", "",
        "run.toml holds every run's complete scenario and, per figure, the runs it draws. To "
        "redraw one figure exactly (the runs are simulated again, deterministically):", "",
        "```sh", f"heli reproduce --figure fig6_case_b --from {o.out}/run.toml --out regenerated", "```",
        "", "or, for one run, copy its `[runs.\"ID\".scenario]` table to a file and run "
        "`heli simulate FILE --out DIR --plot`. From Python: "
        "`heli.reproduce.load_runfile(path).runs[ID]` is the `heli.Scenario`.", "",
        "## Files", "",
        *(f"- `{name}.png`, `{name}.svg`: "
          f"{'beyond' if spec.kind in ('variants', 'signals') else 'counterpart of'} {spec.paper}, {spec.title}"
          + (" (simulation of the experiment's settings)" if spec.run_set in ("section_v", "baselines_v") else "")
          for name, spec in FIGURES.items()),
        "- `metrics.csv`, `metrics.md`: every metric of every run",
        "- `networks.md`: each RBF network's share and activation in every run of `main` and "
        "`section_v`",
        f"- `{TWIN_FIGURE}.png`, `{TWIN_FIGURE}.svg`: the twin's rotor-lag sweep, tracking "
        "after Tf against the lag per controller",
        f"- `{REAL_FIGURE}.png`, `{REAL_FIGURE}.svg`: a real Aero 2's recording against Quanser's set and "
        "the set identified from it (docs/identification.md)",
        f"- `{DESIGN_FIGURE}.png`, `{DESIGN_FIGURE}.svg`: the design space, proposed / comparison "
        "tracking RMS after Tf over the controller network's range x width",
        f"- `{WIND_FIGURE}.png`, `{WIND_FIGURE}.svg`: the wind amplitude sweep, tracking RMS after "
        "the fault transient per controller (docs/wind.md)",
        "- `run.toml`: every run's scenario, the package version, the runs of each figure",
        "- `REPORT.md`: this file", ""]


def write_report(path: str | os.PathLike, o: Outcome) -> None:
    """REPORT.md, from the findings of ``o``."""
    lines = [*_section_iv(o), *_section_v(o), *_beyond(o), *_files(o)]
    with atomic_open(path, "w") as f:
        f.write("\n".join(lines))
