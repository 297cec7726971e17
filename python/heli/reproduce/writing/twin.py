"""The twin in REPORT.md (docs/twin.md): the claim's row and the controllers'
table (:mod:`..judging.twin`), the rotor lag each controller survives, the
gains that survive the measured lag, and ``twin_lag.png``, the tracking cost
against the rotor lag. Every number is read from the twin's runs."""

from __future__ import annotations

import os
from pathlib import Path

from ...config import Rotor
from ...io.atomic import save_figure
from ...io.paths import inside
from ..judging.outcome import Outcome
from ..judging.rules import FAILED_FRACTION
from ..judging.twin import (CLAIM, GainPoint, best_gains, claim_finding, gain_points, label, lag_rows,
                            largest, tracking_text)
from ..planning.twin import GAIN_CASES, LAG_CASES, TWIN_CASES
from .tables import markdown_table

#: The measured rotor step's first-order fit (s), which is the core's default lag.
MEASURED_TAU = Rotor().tau

__all__ = ["twin_section", "draw_twin_figure", "FIGURE"]

#: The figure's file name (png, svg).
FIGURE = "twin_lag"


def twin_section(o: Outcome) -> list[str]:
    """The report's section (every number from the twin's runs)."""
    if "twin" not in o.store.plan.sets:
        return ["Not run."]
    lag_end = next(o.store.plan.run_of("twin_lag", c).scenario.simulation.t_end
                   for s, c in o.store.plan.index if s == "twin_lag")
    return [*_claim_lines(o), *_lag_lines(o, lag_end), *_gain_lines(o, lag_end)]


def _claim_lines(o: Outcome) -> list[str]:
    """The claim's row and each controller's verdict on the twin."""
    verdict, summary, rows = claim_finding(o.store)
    t_end = o.store.plan.run_of("twin", TWIN_CASES[0]).scenario.simulation.t_end
    return [
        "The Section V settings on a virtual Aero 2 whose rotors are modelled (`PlantParams.aero2_twin()`, "
        "docs/twin.md: the DC motors, the amplifier's lag and 2 A current limit, the propellers "
        "fitted to a measured 8 V step), sampled at 500 Hz, with the Aero 2's encoder quantisation "
        "and 0.1 mrad of sensor noise per sample. Simulations, not hardware data.", "",
        *markdown_table(("claim", "rule", "verdict", "measured"),
                        [(CLAIM, f"each controller, oracle and measured form, stays inside the run's "
                                 f"bounds and envelope to t = {t_end:g} s and tracks after Tf with an RMS "
                                 f"within {FAILED_FRACTION:.0%} of the amplitude on both channels",
                          f"**{verdict}**", summary)]), "",
        *markdown_table(("controller (V.B gains)", "stable", "tracks", "tracking RMS after Tf (pitch / yaw)"),
                        rows), ""]


def _lag_lines(o: Outcome, lag_end: float) -> list[str]:
    """The lag sweep: each controller's tracking per tau, the largest it survives."""
    taus = [tau for tau, _, _ in lag_rows(o.store, *LAG_CASES[0])]
    rows = []
    for case, form in LAG_CASES:
        runs = lag_rows(o.store, case, form)
        stable, tracks = largest(runs)
        rows.append((label(case, form), *(tracking_text(m) for _, m, _ in runs), stable, tracks))
    return [
        "### The rotor lag each controller survives", "",
        f"A first-order lag tau on O(sat(u)) (`plant.rotor.model = \"lag\"`) instead of the motor "
        f"model, from 0 to {max(taus):g} s; "
        f"runs to t = {lag_end:g} s. Cells: tracking RMS after Tf (pitch / yaw), or when the run "
        f"diverged. The largest lag counts only if every smaller lag of the sweep was survived "
        f"too. The measured step's first-order fit is tau = {MEASURED_TAU:g} s (docs/twin.md).", "",
        *markdown_table(("controller", *(f"tau = {t:g} s" for t in taus),
                         "largest stable", "largest tracking"), rows), "",
        f"Figure: `{FIGURE}.png`.", ""]


def _gain_rows(o: Outcome, points: list[GainPoint],
               best: dict[tuple[str, str], GainPoint | None]) -> list[tuple]:
    """Per controller: its stable and tracking settings, the least-cost one."""
    no_lag = {cf: next((m for tau, m, _ in lag_rows(o.store, *cf) if tau == 0.0), None)
              for cf in GAIN_CASES}
    rows = []
    for cf in GAIN_CASES:
        pts = [g for g in points if (g.case, g.form) == cf]
        b = best[cf]
        ref = no_lag[cf]
        ref_cost = "-" if ref is None or ref.get("diverged") else tracking_text(ref)
        rows.append((label(*cf), f"{sum(g.stable for g in pts)} of {len(pts)}",
                     f"{sum(g.tracks for g in pts)} of {len(pts)}",
                     "none" if b is None else f"c1 = {b.c1:g}, c2 = {b.c2:g}, P x {b.P:g}",
                     "-" if b is None else tracking_text({"tracking_rms_post": b.rms}),
                     "-" if b is None else f"{b.cost:.1%}", ref_cost))
    return rows


def _gain_lines(o: Outcome, lag_end: float) -> list[str]:
    """The gain sweep: the gains that survive the measured lag, and which none do."""
    points = gain_points(o.store)
    best = best_gains(o.store)
    grid = {k: sorted({getattr(g, k) for g in points}, reverse=True) for k in ("c1", "c2", "P")}
    lines = ["### Gains that survive the measured lag", "",
             f"A sweep on the batch runner over c1 in {grid['c1']}, c2 in {grid['c2']} and a "
             f"factor on the observer's P11, P12, P21, P22 in {grid['P']} (the V.B values are "
             f"c1 = 18, c2 = 19, factor 1), each controller on the twin (motor model), to "
             f"t = {lag_end:g} s. Stable: inside the bounds to the end; tracks: RMS after Tf "
             f"within {FAILED_FRACTION:.0%} of the amplitude. Cost: the larger channel's tracking "
             "RMS after Tf over its amplitude.", "",
             *markdown_table(("controller", "stable settings", "tracking settings",
                              "least-cost stable setting", "its tracking RMS after Tf",
                              "its cost", "V.B gains without rotor lag"), _gain_rows(o, points, best)), ""]
    none_track = [label(*cf) for cf in GAIN_CASES
                  if not any(g.tracks for g in points if (g.case, g.form) == cf)]
    none_stable = [label(*cf) for cf in GAIN_CASES if best[cf] is None]
    if none_stable:
        lines += [f"**No setting of the sweep keeps {', '.join(none_stable)} stable on the twin.**", ""]
    if none_track:
        lines += [f"**No setting of the sweep makes {', '.join(none_track)} track within "
                  f"{FAILED_FRACTION:.0%} of the amplitude on the twin**: the paper's structure with "
                  "lower gains stays stable at best, at the tracking cost above.", ""]
    lines += ["The `exp_*_twin` presets start from the least-cost stable settings of the full run "
              "(docs/twin.md).", ""]
    return lines


def draw_twin_figure(o: Outcome, out_dir: str | os.PathLike) -> list[Path]:
    """``twin_lag.png`` / ``.svg``: tracking cost against the rotor lag, per controller."""
    # matplotlib loads only when a figure is drawn (figures.py).
    from matplotlib.figure import Figure

    if "twin_lag" not in o.store.plan.sets:
        return []
    fig = Figure(figsize=(7.5, 4.4), dpi=100)
    ax = fig.subplots()
    for k, (case, form) in enumerate(LAG_CASES):
        top = 1.0 * 1.25 ** k  # the diverged runs' row, one per controller
        rows = lag_rows(o.store, case, form)
        amp = o.store.plan.run_of("twin", case).scenario.reference.amplitude
        ts = [t for t, m, _ in rows if not m.get("diverged")]
        cs = [max(r / a for r, a in zip(m["tracking_rms_post"], amp)) for _, m, _ in rows
              if not m.get("diverged")]
        line, = ax.plot(ts, cs, "o-", label=label(case, form))
        bad = [t for t, m, _ in rows if m.get("diverged")]
        ax.plot(bad, [top] * len(bad), "x", color=line.get_color(), ms=9)
    ax.axhline(FAILED_FRACTION, color="k", lw=0.8, ls="--")
    ax.axvline(MEASURED_TAU, color="grey", lw=0.8, ls=":")
    ax.set_yscale("log")
    ax.set_xlabel("rotor lag tau (s); dotted: the measured step's first-order fit")
    ax.set_ylabel("tracking RMS after Tf / amplitude (larger channel)")
    ax.set_title("Section V controllers and the baselines on the twin with a first-order rotor lag\n"
                 "x at the top: diverged; dashed: tracking fails above (10 % of the amplitude)",
                 fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths = [inside(out_dir, f"{FIGURE}.png"), inside(out_dir, f"{FIGURE}.svg")]
    save_figure(fig, paths[0], dpi=100)
    save_figure(fig, paths[1], dpi=100, metadata={"Date": None})
    return paths
