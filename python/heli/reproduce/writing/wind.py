"""Section V's wind in REPORT.md (docs/wind.md): the wind claim's row of the
Section V table and its section (:mod:`..judging.wind`), the amplitude
sweep's table of where each controller's tracking leaves the accurate band,
and ``wind_sweep.png``. Every number is read from this run's metrics and measures."""

from __future__ import annotations

import os
from pathlib import Path

from ...config import Disturbance
from ...io.atomic import save_figure
from ...io.paths import inside
from ..judging.finding import NO_NUMBER, case_label, num
from ..judging.inert import claim_flags
from ..judging.outcome import Outcome
from ..judging.rules import ACCURATE_FRACTION
from ..judging.wind import WIND_CLAIM, in_band, leaves_band, windows
from ..planning.cases import SECTION_V_MAP
from ..planning.wind import (QUICK_SWEEP_AMPLITUDES, SWEEP_AMPLITUDES, SWEEP_CASES, SWEEP_SET, WIND_SET,
                             sweep_label)
from .tables import markdown_table

__all__ = ["FIGURE", "wind_rows", "wind_section", "draw_wind_figure"]

#: The sweep figure's file name (png, svg).
FIGURE = "wind_sweep"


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
            settled = windows(e)[1]
            if settled is None:
                cells.append(num(e, NO_NUMBER))
                continue
            rel = [settled[j] / e.amplitude[j] for j in range(2)]
            mark = "" if all(in_band(settled, e.amplitude)) else " (outside)"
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
    # matplotlib loads only when a figure is drawn (figures.py).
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
            settled = [windows(e)[1] for e in entries]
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
