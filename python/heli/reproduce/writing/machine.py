"""What works on the machine in REPORT.md (docs/ftc-machine.md): the
claim's row and, per controller, the twin at the V.B settings, the rotor
lag, the wind, the Monte Carlo of drawn twins and the identified twin
(:mod:`..judging.machine`). Every number is read from the runs."""

from __future__ import annotations

import math

import numpy as np

from ..judging.machine import (CLAIM, LABELS, SWEEP_FRACTION, Judged, claim_finding, judged, largest_point,
                               monte_carlo, point_rows)
from ..judging.rules import ACCURATE_FRACTION
from ..planning.machine import CONTROLLERS, MC_DT, MC_KEYS, MC_SEED, MC_SPREAD, SETS
from ..running.store import Store
from .tables import markdown_table

__all__ = ["machine_section", "machine_seconds"]


def _cells(j: Judged) -> tuple[str, ...]:
    """stable, tracks, RMS (mrad and %), settle, peak |u|, peak current."""
    if not j.stable:
        return ("no", "no", j.divergence or "diverged", "-", f"{j.peak_u:.1f}", _amps(j))
    assert j.rms is not None and j.relative is not None
    rms = f"{j.rms[0] * 1e3:.2f} / {j.rms[1] * 1e3:.2f} ({j.relative[0]:.2%} / {j.relative[1]:.2%})"
    settle = "not settled" if j.settle is None else f"{j.settle:.2f}"
    return ("yes", "yes" if j.tracks else "no", rms, settle, f"{j.peak_u:.1f}", _amps(j))


def _amps(j: Judged) -> str:
    return "-" if j.peak_current is None else f"{j.peak_current:.2f}"


_HEAD = ("controller", "stable", "tracks", "RMS from Tf + 1 s, pitch / yaw (mrad, % of amplitude)",
         "lambda_hat settle (s)", "peak abs(u) (V)", "peak current (A)")


def _table(store: Store, set_name: str) -> list[str]:
    rows = [(LABELS[c], *_cells(judged(store, store.plan.index[(set_name, c)], ACCURATE_FRACTION)))
            for c in CONTROLLERS if (set_name, c) in store.plan.index]
    return markdown_table(_HEAD, rows)


def _cell(j: Judged) -> str:
    return "div." if not j.stable else f"{j.worst:.2%}"


def _sweep(store: Store, set_name: str, key: str, unit: str) -> list[str]:
    rows = point_rows(store, set_name, key)
    points = [v for v, _ in next(iter(rows.values()))] if rows else []
    body = [(LABELS[c], *(_cell(j) for _, j in runs), *largest_point(runs)) for c, runs in rows.items()]
    return markdown_table(("controller", *(f"{key} = {p:g} {unit}" for p in points),
                           "largest stable", f"largest tracking within {SWEEP_FRACTION:.0%}"), body)


def _monte_carlo(store: Store) -> list[str]:
    rows = []
    for case, mc in monte_carlo(store).items():
        finite = [w for w in mc.worst if math.isfinite(w)]
        spread = (f"{np.median(finite):.2%} / {max(finite):.2%}" if finite else "-")
        settle = "-" if mc.settle_max is None else f"{mc.settle_max:.2f}"
        fails = ", ".join(mc.failures[:12]) + (" ..." if len(mc.failures) > 12 else "") or "none"
        rows.append((LABELS[case], f"{mc.stable} / {mc.draws}", f"{mc.within_sweep}", f"{mc.within_accurate}",
                     spread, settle + (f" ({mc.unsettled} not settled)" if mc.unsettled else ""),
                     f"{mc.peak_u:.1f}", fails))
    return markdown_table(("controller", "stable", f"within {SWEEP_FRACTION:.0%}",
                           f"within {ACCURATE_FRACTION:.0%}", "worst-channel RMS, median / max",
                           "lambda_hat settle, max (s)", "peak abs(u) (V)",
                           f"draws not within {SWEEP_FRACTION:.0%}"), rows)


def _end(store: Store, set_name: str) -> float:
    """The horizon (s) of a set's runs."""
    return max(store.plan.runs[rid].scenario.simulation.t_end for (s, _), rid in store.plan.index.items()
               if s == set_name)


def machine_seconds(store: Store) -> float:
    """The summed run seconds of the machine's sets' own runs (those it shares
    with an earlier set count there)."""
    return sum(store.seconds[rid] for rid, run in store.plan.runs.items() if run.members[0][0] in SETS)


def machine_section(store: Store) -> list[str]:
    """The report's section (module docstring)."""
    if "machine" not in store.plan.sets:
        return ["Not run."]
    verdict, summary, _ = claim_finding(store)
    sc = store.plan.run_of("machine", CONTROLLERS[-1]).scenario
    t_end, tf, lam = sc.simulation.t_end, sc.fault.Tf, sc.fault.lambda_target()
    ends = {name: _end(store, name) for name in ("machine_lag", "machine_mc")}
    return [
        "Every controller on what a real Aero 2 shows: the twin (`PlantParams.aero2_twin()`, its rotors' "
        "motor model, 2 A), sampled at 500 Hz with the Aero 2's encoders and 0.1 mrad of noise, +-24 V, "
        f"lambda = {lam:g} at Tf = {tf:g} s; the paper's controllers at the V.B gains (oracle form), the "
        "baselines, and the lag-aware controllers (measured signals only; docs/ftc-machine.md). Tracking "
        "is the RMS from Tf + 1 s to the end. Simulations, not hardware data.", "",
        *markdown_table(("claim", "rule", "verdict", "measured"),
                        [(CLAIM, f"at least one controller stays inside its bounds to t = {t_end:g} s and "
                                 f"tracks from Tf + 1 s with an RMS within {ACCURATE_FRACTION:.0%} of the "
                                 "amplitude on both channels", f"**{verdict}**", summary)]), "",
        "### On the twin", "", *_table(store, "machine"), "",
        "### The rotor lag", "",
        "A first-order lag tau instead of the motor model (`plant.rotor.model = \"lag\"`; 0: none), to "
        f"t = {ends['machine_lag']:g} s. Cells: the larger channel's RMS from Tf + 1 s over its amplitude, "
        "or div.", "",
        *_sweep(store, "machine_lag", "tau", "s"), "",
        "### The wind", "", f"The gusts of docs/wind.md on the twin, to t = {ends['machine_lag']:g} s; cells "
        "as above.", "",
        *_sweep(store, "machine_wind", "wind", "N m"), "",
        "### Drawn twins (Monte Carlo)", "",
        f"Seeded ({MC_SEED}): each of {', '.join(MC_KEYS)} and the rotor's time constant drawn uniform "
        f"within +-{MC_SPREAD:.0%} per twin (the controllers' models nominal), to t = {ends['machine_mc']:g} s, "
        f"RK4 sub-steps of {MC_DT * 1e3:g} ms; the current is not replayed here.", "",
        *_monte_carlo(store), "",
        "### The identified twin", "",
        "`PlantParams.aero2_identified_twin()` (docs/identification.md): its quadratic propeller, pivot "
        "gravity, bias and damping, the yaw free and the stops on; the lag-aware controllers with the "
        "identified set as their model (`exp_b_ftc_identified`, `exp_b_ftlqr_identified`).", "",
        *_table(store, "machine_identified"), "",
        f"The machine's own runs took {machine_seconds(store):.1f} s of run time (summed over the runs, "
        "on the cores they shared).", ""]
