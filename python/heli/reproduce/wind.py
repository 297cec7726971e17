"""Section V's wind in the audit (docs/wind.md): the run sets with the fan's
gusts (the controllers of Figs. 12-13 and the measured-signal form), the claim
"the proposed controller keeps tracking under wind disturbances", and the
sweep of the wind amplitude that shows where each controller's tracking after
the fault leaves the accurate band (a table and ``wind_sweep.png``). Every
number is read from this run's metrics and measures."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..io.atomic import save_figure
from ..config import Disturbance
from ..io.paths import inside
from .audit import SECTION_V_MAP, Claim, Entry, Finding, Lookup, NO_NUMBER, case_label, num, pair
from .cases import Variant
from .inert import claim_flags
from .outcome import Outcome, Store
from .rules import ACCURATE_FRACTION, QUICK_S, tally
from .tables import markdown_table

if TYPE_CHECKING:
    from .cases import Plan

__all__ = ["WIND_SET", "WIND_MEASURED_SET", "SWEEP_SET", "WIND_CASES", "SWEEP_CASES",
           "SWEEP_AMPLITUDES", "QUICK_SWEEP_AMPLITUDES", "WIND_CLAIM", "FIGURE", "wind_sets",
           "judge_wind", "wind_rows", "wind_section", "draw_wind_figure", "sweep_label",
           "leaves_band"]

#: The run sets: the wind presets, their measured-signal form, the amplitude sweep.
WIND_SET = "section_v_wind"
WIND_MEASURED_SET = "section_v_wind_measured"
SWEEP_SET = "wind_sweep"
#: The controllers under the wind (Figs. 12-13) and the LQR / PID baselines
#: (docs/baselines.md), as ``exp_*_wind`` presets; a new controller kind joins
#: by its preset here and in SWEEP_CASES.
WIND_CASES = ("exp_b_proposed_wind", "exp_b_comparison_wind", "exp_c_no_compensation_wind",
              "exp_b_lqr_wind", "exp_b_pid_wind")
#: The proposed controller's preset, judged by the claim.
PROPOSED = WIND_CASES[0]
#: The sweep's controllers (the no-wind Section V presets, the wind set on them).
SWEEP_CASES = ("exp_b_proposed", "exp_b_comparison", "exp_c_no_compensation", "exp_b_lqr", "exp_b_pid")
#: Gust amplitudes of the sweep (N m RMS per channel): 0 to 8 x the default
#: (0.01 N m); the pitch rotor's torque at 24 V on the Aero 2 is 0.077 N m.
SWEEP_AMPLITUDES = (0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08)
QUICK_SWEEP_AMPLITUDES = (0.0, 0.04)
#: The sweep figure's file name (png, svg).
FIGURE = "wind_sweep"


def sweep_label(case: str, amplitude: float) -> str:
    """The case label of one point of the amplitude sweep."""
    return f"{case},wind={amplitude:g}"


def wind_sets(out: Plan, keys: dict[str, str], quick: bool) -> None:
    """Add the wind sets to a plan: the wind presets to 30 s (oracle and
    measured form), the sweep to Tf + SHORT_AFTER_TF (``--quick``: 3 s, two amplitudes)."""
    from .cases import _add_set, scenario_for

    _add_set(out, keys, Variant(WIND_SET, "Section V settings, simulated, with the fan's wind "
                                "(docs/wind.md)", {}, "wind", "full", cases=WIND_CASES), quick)
    _add_set(out, keys, Variant(WIND_MEASURED_SET, "Section V settings, simulated, with the fan's "
                                "wind, measured-signal form", {}, "wind", "full", form="measured",
                                cases=(PROPOSED,)), quick)
    sweep = Variant(SWEEP_SET, "wind amplitude sweep on the Section V controllers", {}, "wind",
                    "short", cases=())
    out.sets[SWEEP_SET] = sweep
    for case in SWEEP_CASES:
        base = scenario_for(case, sweep, quick)
        for a in QUICK_SWEEP_AMPLITUDES if quick else SWEEP_AMPLITUDES:
            out.add(SWEEP_SET, sweep_label(case, a),
                    base.with_({"disturbance.kind": "gusts", "disturbance.amplitude": a}), keys)


# -- the claim -----------------------------------------------------------------------

def _in_band(values: list[float] | None, amp: tuple[float, float]) -> list[bool]:
    if values is None:
        return [False, False]
    return [values[j] < ACCURATE_FRACTION * amp[j] for j in range(2)]


def _windows(e: Entry) -> tuple[list[float] | None, list[float] | None]:
    """Tracking RMS before Tf (the core's) and after the transient (rad)."""
    if e.diverged:
        return None, None
    return e.metrics.get("tracking_rms_pre"), e.measures.tracking_rms_settled


def leaves_band(store: Store, case: str) -> str:
    """Where ``case``'s tracking RMS after the transient leaves the accurate
    band on a channel (or the run diverges): the smallest swept amplitude."""
    points = [a for a in SWEEP_AMPLITUDES if (SWEEP_SET, sweep_label(case, a)) in store.plan.index]
    for a in points:
        e = store.entry(SWEEP_SET, sweep_label(case, a))
        if not all(_in_band(_windows(e)[1], e.amplitude)):
            return "at 0 (outside already without wind)" if a == 0.0 else f"at {a:g} N m"
    return f"beyond {points[-1]:g} N m (in the band at every point)" if points else "not run"


def _calm(store: Store, key: tuple[str, str]) -> str:
    """The tracking RMS after the transient of a run without wind, if planned."""
    if key not in store.plan.index:
        return "not run"
    e = store.entry(*key)
    return num(e, pair(_windows(e)[1]))


def _row(e: Entry, signals: str, calm: str, sweep: str) -> tuple[tuple[str, ...], list[bool]]:
    """A controller's row of the claim's table, and its four in-band tests."""
    pre, settled = _windows(e)
    ok = _in_band(pre, e.amplitude) + _in_band(settled, e.amplitude)
    return (case_label(e.case), signals, num(e, pair(pre)), num(e, pair(settled)),
            "yes" if all(ok) else "no", calm, sweep), ok


def _judge(get: Lookup, store: Store) -> Finding:
    """The proposed controller under the default gusts: tracking RMS before Tf
    and after the transient within the accurate band, both channels."""
    rows, met = [], []
    for case in WIND_CASES:
        calm = case.removesuffix("_wind")
        row, ok = _row(get(case), "oracle", _calm(store, ("section_v", calm)), leaves_band(store, calm))
        rows.append(row)
        if case == PROPOSED:
            met = ok
    if (WIND_MEASURED_SET, PROPOSED) in store.plan.index:
        twin = ("section_v_measured", PROPOSED.removesuffix("_wind"))
        rows.append(_row(store.entry(WIND_MEASURED_SET, PROPOSED), "measured", _calm(store, twin),
                         "not swept")[0])
    p = get(PROPOSED)
    pre, settled = _windows(p)
    summary = (f"proposed under {Disturbance().amplitude[0]:g} N m gusts: RMS before Tf "
               f"{num(p, pair(pre) + ' rad')}, after the transient {num(p, pair(settled) + ' rad')} "
               f"({sum(met)} of 4 in the band); in the sweep it leaves the band "
               f"{leaves_band(store, PROPOSED.removesuffix('_wind'))}")
    return Finding(tally(met), summary,
                   ("controller", "signals", "theta/psi RMS before Tf (rad)",
                    "after the transient (rad)", "accurate (both windows, both channels)",
                    "after the transient without wind (rad)", "sweep: leaves the band"), rows)


def _not_by_audit(get: Lookup, m: object) -> Finding:
    raise NotImplementedError("the wind claim reads two run sets: judge it with judge_wind")


#: The claim; judged by :func:`judge_wind`, not by ``claims.audit`` (it reads
#: the wind set, the no-wind ``section_v`` and the sweep). Its inert-network
#: flags read the proposed and comparison runs of the wind set.
WIND_CLAIM = Claim(
    "wind_tracking",
    "The proposed controller keeps tracking under wind disturbances (Section V).",
    f"under the fan's gusts (docs/wind.md defaults: {Disturbance().amplitude[0]:g} N m RMS per "
    f"channel, {Disturbance().bandwidth:g} Hz), the proposed controller's theta and psi tracking "
    f"RMS before Tf and after the transient (Tf + {QUICK_S:g} s to the end) within "
    f"{ACCURATE_FRACTION:.0%} of the amplitude (4 numbers). All four: holds; some: in part; none: "
    "does not hold. The other controllers and the measured-signal form are shown, not judged.",
    _not_by_audit, sections=("V",),
    needs=lambda m: WIND_CASES[:2], networks=("controller", "observer"))


def judge_wind(store: Store) -> dict[str, Finding]:
    """The wind claim's finding, if the plan ran the wind set."""
    if WIND_SET not in store.plan.sets:
        return {}
    finding = _judge(store.lookup(WIND_SET), store)
    finding.claim, finding.section = WIND_CLAIM, "V"
    return {WIND_CLAIM.id: finding}


# -- the report ------------------------------------------------------------------------

def _inert(o: Outcome) -> str:
    return claim_flags(o.store.lookup(WIND_SET), SECTION_V_MAP, WIND_CLAIM) or "none"


def wind_rows(o: Outcome) -> list[tuple[str, str, str, str]]:
    """The wind claim's row of the Section V verdict table."""
    return [(f.text, f.verdict, f.summary, _inert(o)) for f in o.wind.values()]


def _sweep_table(o: Outcome) -> list[str]:
    p = o.store.plan
    amps = [a for a in SWEEP_AMPLITUDES
            if any((SWEEP_SET, sweep_label(c, a)) in p.index for c in SWEEP_CASES)]
    rows = []
    for a in amps:
        cells = [f"{a:g}"]
        for case in SWEEP_CASES:
            key = (SWEEP_SET, sweep_label(case, a))
            if key not in p.index:
                cells.append("-")
                continue
            e = o.store.entry(*key)
            settled = _windows(e)[1]
            if settled is None:
                cells.append(num(e, NO_NUMBER))
                continue
            rel = [settled[j] / e.amplitude[j] for j in range(2)]
            mark = "" if all(_in_band(settled, e.amplitude)) else " (outside)"
            cells.append(f"{100 * rel[0]:.2g} / {100 * rel[1]:.2g} %{mark}")
        rows.append(cells)
    return markdown_table(("gust amplitude (N m RMS)", *(case_label(c) for c in SWEEP_CASES)), rows)


def wind_section(o: Outcome) -> list[str]:
    """The REPORT.md section on the wind, as lines."""
    if not o.wind:
        return ["(not run)"]
    f = o.wind[WIND_CLAIM.id]
    p = o.store.plan
    sweep = p.run_of(SWEEP_SET, sweep_label(SWEEP_CASES[0], QUICK_SWEEP_AMPLITUDES[0]))
    horizon = sweep.scenario.simulation.t_end
    lines = [
        "Section V runs every experiment under an industrial fan. Here the fan is the `gusts` "
        "disturbance of docs/wind.md: a torque added to (1)-(2), first-order filtered noise of "
        f"{Disturbance().amplitude[0]:g} N m RMS per channel and {Disturbance().bandwidth:g} Hz "
        "bandwidth, the same realisation (seed) for every controller. SIMULATED, not hardware data.",
        "", f"### {f.text}", "", f"Rule: {WIND_CLAIM.rule}", "",
        f"Verdict: **{f.verdict}** ({f.summary}).", "", *markdown_table(f.headers, f.rows), "",
        "### Wind amplitude sweep", "",
        f"Each run to {horizon:g} s (Tf {sweep.scenario.fault.Tf:g} s), gusts of the amplitude in the "
        "first column on both channels, the same seed throughout. Each cell: tracking RMS after the "
        "transient (Tf + 1 s to the end), pitch / yaw, in % of the reference amplitude; 'accurate' "
        f"is below {100 * ACCURATE_FRACTION:g} %.", "", *_sweep_table(o), "",
        "Where each controller leaves the accurate band: "
        + "; ".join(f"{case_label(c)}: {leaves_band(o.store, c)}" for c in SWEEP_CASES) + ".", "",
        f"Figure: `{FIGURE}.png` / `{FIGURE}.svg`.", "",
    ]
    return lines


def draw_wind_figure(o: Outcome, out_dir: str | os.PathLike) -> list[Path]:
    """``wind_sweep.png`` / ``.svg``: tracking RMS after the transient over the
    gust amplitude, per channel, one line per controller, the band drawn."""
    from matplotlib.figure import Figure

    if SWEEP_SET not in o.store.plan.sets:
        return []
    p = o.store.plan
    fig = Figure(figsize=(11.0, 4.4), dpi=100)
    axes = fig.subplots(1, 2)
    for k, case in enumerate(SWEEP_CASES):
        amps = [a for a in SWEEP_AMPLITUDES if (SWEEP_SET, sweep_label(case, a)) in p.index]
        entries = [o.store.entry(SWEEP_SET, sweep_label(case, a)) for a in amps]
        for j, ax in enumerate(axes):
            settled = [_windows(e)[1] for e in entries]
            ys = [float("nan") if v is None else 100 * v[j] / e.amplitude[j]
                  for v, e in zip(settled, entries)]
            ax.plot(amps, ys, marker="o", color=f"C{k}", label=case_label(case))
            for a, y, e in zip(amps, ys, entries):
                if e.diverged:
                    ax.axvline(a, color=f"C{k}", ls=":", lw=1.0)
    for j, (ax, name) in enumerate(zip(axes, ("pitch (theta)", "yaw (psi)"))):
        ax.axhline(100 * ACCURATE_FRACTION, color="k", lw=0.8, ls="--", label="accurate band")
        ax.axvline(Disturbance().amplitude[j], color="0.5", lw=0.8, ls="-.", label="default gusts")
        ax.set_yscale("log")
        ax.set_xlabel("gust amplitude, RMS torque per channel (N m)")
        ax.set_ylabel("tracking RMS after the transient (% of amplitude)")
        ax.set_title(name, fontsize=10)
        ax.grid(True, lw=0.3, alpha=0.6)
    axes[0].legend(fontsize=8)
    horizon = p.run_of(SWEEP_SET, sweep_label(SWEEP_CASES[0], QUICK_SWEEP_AMPLITUDES[0]))
    fig.suptitle("SIMULATION of the Section V settings under the fan's gusts (docs/wind.md): tracking "
                 f"after the fault transient, runs to {horizon.scenario.simulation.t_end:g} s",
                 fontsize=10)
    fig.text(0.5, 0.01, f"Dashed: the accurate band ({ACCURATE_FRACTION:.0%} of the reference amplitude); "
             "dotted vertical: a diverged run (no point).", ha="center", fontsize=8)
    fig.subplots_adjust(left=0.08, right=0.98, top=0.88, bottom=0.17, wspace=0.3)
    paths = [inside(out_dir, f"{FIGURE}.png"), inside(out_dir, f"{FIGURE}.svg")]
    save_figure(fig, paths[0], dpi=100)
    save_figure(fig, paths[1], dpi=100, metadata={"Date": None})
    return paths
