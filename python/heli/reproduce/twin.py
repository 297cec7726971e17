"""The twin in ``heli reproduce`` (docs/twin.md): the Section V controllers on
a virtual Aero 2 with its measured rotor lag (``PlantParams.aero2_twin``),
a sweep over a first-order rotor lag from 0 to 0.3 s, the gains (c1, c2, the
observer's P) that survive the measured lag, and their claim row, tables
and figure. Every number in the report's section is read from these runs.

Run sets (kind "twin", not part of the Section IV audit):

- ``twin``: the Section V settings (55 nodes, lambda = 0.7, +-24 V, the V.B
  gains) sampled at 500 Hz with the Aero 2's encoder quantisation and sensor
  noise, on the twin; the proposed, comparison and no-compensation
  controllers, oracle and measured-signal form;
- ``twin_lag``: the same with ``plant.rotor.model = "lag"`` at each tau of
  :data:`LAG_TAUS` (0: no rotor model), per controller of :data:`LAG_CASES`;
- ``twin_gains``: c1 x c2 x the observer's P scale (:data:`GAIN_GRID`) on the
  twin, per controller of :data:`GAIN_CASES`."""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..io.atomic import save_figure
from ..config import Scenario
from ..io.paths import inside
from ..config.presets import TWIN
from .cases import Plan, Variant, scenario_for
from .outcome import Outcome
from .rules import FAILED_FRACTION, tally
from .tables import markdown_table

__all__ = ["TWIN_CASES", "BASELINE_CASES", "LAG_TAUS", "LAG_CASES", "GAIN_GRID", "GAIN_CASES", "TWIN_SETTINGS",
           "twin_sets", "twin_section", "draw_twin_figure", "FIGURE", "CLAIM", "survives",
           "best_gains", "gain_overrides"]

#: The Section V controllers (Figs. 12-13).
TWIN_CASES = ("exp_b_proposed", "exp_b_comparison", "exp_c_no_compensation")
#: The LQR / PID baselines (docs/baselines.md): on the twin and in the lag
#: sweep, not in the gain sweep (c1, c2 and P are not theirs).
BASELINE_CASES = ("exp_b_lqr", "exp_b_pid")
#: The first-order rotor lags of the sweep, s (0: the plant receives O(sat(u)) at once).
LAG_TAUS = (0.0, 0.005, 0.01, 0.015, 0.02, 0.03, 0.05, 0.1, 0.16, 0.2, 0.3)
QUICK_LAG_TAUS = (0.0, 0.02, 0.16)
#: (case, form) rows of the gain sweep and of the lag sweep (the baselines too).
GAIN_CASES = tuple((c, "oracle") for c in TWIN_CASES) + (("exp_b_proposed", "measured"),)
LAG_CASES = GAIN_CASES + tuple((c, "oracle") for c in BASELINE_CASES)
#: c1, c2 of (43)-(53) and the factor on the observer's P11, P12, P21, P22.
GAIN_GRID = {"c1": (18.0, 9.0, 4.0, 2.0, 1.5, 1.0, 0.7, 0.5, 0.3, 0.2),
             "c2": (19.0, 9.0, 4.0, 2.0, 1.0, 0.5, 0.25, 0.1),
             "P": (1.0, 0.3, 0.1, 0.03)}
QUICK_GAIN_GRID = {"c1": (18.0, 1.0), "c2": (19.0, 0.5), "P": (1.0,)}
#: What the twin adds to the Section V presets (the ``exp_*_twin`` presets' settings).
TWIN_SETTINGS: dict[str, Any] = TWIN
#: The claim row's text.
CLAIM = "the Section V controllers work on an Aero 2 with its measured rotor lag"
#: The figure's file name (png, svg).
FIGURE = "twin_lag"

_KINDS = {"exp_b_proposed": "proposed", "exp_b_comparison": "comparison",
          "exp_c_no_compensation": "no compensation", "exp_b_lqr": "LQR baseline",
          "exp_b_pid": "PID baseline"}


def _label(case: str, form: str) -> str:
    return _KINDS[case] + (" (measured form)" if form == "measured" else "")


def lag_overrides(tau: float) -> dict[str, Any]:
    """The twin with a first-order rotor lag tau (0: no rotor model)."""
    if tau == 0.0:
        return {"plant.rotor.model": "off"}
    return {"plant.rotor.model": "lag", "plant.rotor.tau": tau}


def gain_overrides(base: Scenario, c1: float, c2: float, p: float) -> dict[str, Any]:
    """c1, c2 and the observer's P scaled by p, on ``base``'s values."""
    ob = base.observer
    return {"controller.c1": c1, "controller.c2": c2, "observer.P11": ob.P11 * p,
            "observer.P12": ob.P12 * p, "observer.P21": ob.P21 * p, "observer.P22": ob.P22 * p}


def _key(case: str, form: str, **values: float) -> str:
    return ",".join([f"{case}{'_measured' if form == 'measured' else ''}",
                     *(f"{k}={v:g}" for k, v in values.items())])


def twin_sets(out: Plan, keys: dict[str, str], quick: bool) -> None:
    """Add the twin's run sets to the plan (module docstring)."""
    for form in ("oracle", "measured"):
        v = Variant(f"twin{'_measured' if form == 'measured' else ''}",
                    f"Section V settings on the twin (aero2_twin), {form} signals", TWIN_SETTINGS,
                    "twin", "full", form=form, cases=TWIN_CASES)
        out.sets[v.name] = v
        for case in TWIN_CASES + (BASELINE_CASES if form == "oracle" else ()):
            out.add(v.name, case, scenario_for(case, v, quick), keys)
    lag = Variant("twin_lag", "the twin's settings with a first-order rotor lag tau", TWIN_SETTINGS,
                  "twin", "short", cases=())
    gains = Variant("twin_gains", "the twin with c1, c2 and the observer's P scaled down",
                    TWIN_SETTINGS, "twin", "short", cases=())
    out.sets[lag.name], out.sets[gains.name] = lag, gains
    grid = QUICK_GAIN_GRID if quick else GAIN_GRID
    for case, form in LAG_CASES:
        base = scenario_for(case, Variant("", "", TWIN_SETTINGS, "twin", "short", form=form), quick)
        for tau in (QUICK_LAG_TAUS if quick else LAG_TAUS):
            out.add(lag.name, _key(case, form, tau=tau), base.with_(lag_overrides(tau)), keys)
        if (case, form) not in GAIN_CASES:
            continue
        for c1, c2, p in itertools.product(grid["c1"], grid["c2"], grid["P"]):
            out.add(gains.name, _key(case, form, c1=c1, c2=c2, P=p),
                    base.with_(gain_overrides(base, c1, c2, p)), keys)


# -- judging ------------------------------------------------------------------------------

def _metrics(o: Outcome, set_name: str, case: str) -> dict:
    return o.store.metrics[o.store.plan.index[(set_name, case)]]


def _bound(o: Outcome, set_name: str, case: str) -> tuple[float, float]:
    amp = o.store.plan.run_of(set_name, case).scenario.reference.amplitude
    return (FAILED_FRACTION * amp[0], FAILED_FRACTION * amp[1])


def survives(m: dict, bound: tuple[float, float]) -> tuple[bool, bool]:
    """(stable: the run stayed inside its bounds to the end, tracks: and its
    tracking RMS after Tf is within ``bound`` on both channels)."""
    if m.get("diverged"):
        return False, False
    rms = m.get("tracking_rms_post") or (None, None)
    return True, all(r is not None and r <= b for r, b in zip(rms, bound))


def _rms(m: dict) -> str:
    if m.get("diverged"):
        return f"diverged at {m.get('t_diverged', math.nan):.2f} s"
    r = m["tracking_rms_post"]
    return f"{r[0] * 1000:.1f} / {r[1] * 1000:.1f} mrad"


@dataclass(frozen=True)
class GainPoint:
    case: str
    form: str
    c1: float
    c2: float
    P: float
    stable: bool
    tracks: bool
    #: The larger channel's tracking RMS after Tf over its channel's amplitude (inf: diverged).
    cost: float
    rms: tuple[float, float] | None


def _gain_points(o: Outcome) -> list[GainPoint]:
    p = o.store.plan
    out = []
    for (s, label), rid in p.index.items():
        if s != "twin_gains":
            continue
        head, *vals = label.split(",")
        v = {k: float(x) for k, x in (kv.split("=") for kv in vals)}
        form = "measured" if head.endswith("_measured") else "oracle"
        case = head.removesuffix("_measured")
        m, run = o.store.metrics[rid], p.runs[rid]
        amp = run.scenario.reference.amplitude
        stable, tracks = survives(m, (FAILED_FRACTION * amp[0], FAILED_FRACTION * amp[1]))
        rms = None if not stable else tuple(m["tracking_rms_post"])
        cost = math.inf if rms is None else max(r / a for r, a in zip(rms, amp))
        out.append(GainPoint(case, form, v["c1"], v["c2"], v["P"], stable, tracks, cost, rms))
    return out


def best_gains(o: Outcome) -> dict[tuple[str, str], GainPoint | None]:
    """Per (case, form): the stable setting of least tracking cost (None: none stable)."""
    best: dict[tuple[str, str], GainPoint | None] = {cf: None for cf in GAIN_CASES}
    for g in _gain_points(o):
        b = best.get((g.case, g.form))
        if g.stable and (b is None or g.cost < b.cost):
            best[(g.case, g.form)] = g
    return best


def _taus(o: Outcome, case: str, form: str) -> list[tuple[float, dict, tuple[float, float]]]:
    p = o.store.plan
    head = case + ("_measured" if form == "measured" else "")
    rows = []
    for (s, label), rid in p.index.items():
        if s == "twin_lag" and label.split(",")[0] == head:
            tau = float(label.split("tau=")[1])
            amp = p.runs[rid].scenario.reference.amplitude
            rows.append((tau, o.store.metrics[rid], (FAILED_FRACTION * amp[0], FAILED_FRACTION * amp[1])))
    return sorted(rows, key=lambda r: r[0])


def _largest(rows) -> tuple[str, str]:
    """(largest tau it stays stable at, largest tau it tracks at), each with
    every smaller tau of the sweep also survived."""
    out = []
    for k in (0, 1):
        ok = None
        for tau, m, bound in rows:
            if not survives(m, bound)[k]:
                break
            ok = tau
        out.append("none" if ok is None else f"{ok:g} s")
    return out[0], out[1]


def claim_finding(o: Outcome) -> tuple[str, str, list[tuple]]:
    """(verdict, measured summary, rows) of :data:`CLAIM` on the twin's runs."""
    rows, met = [], []
    for form, set_name in (("oracle", "twin"), ("measured", "twin_measured")):
        for case in TWIN_CASES:
            m = _metrics(o, set_name, case)
            stable, tracks = survives(m, _bound(o, set_name, case))
            met.append(tracks)
            rows.append((_label(case, form), "yes" if stable else "no", "yes" if tracks else "no", _rms(m)))
    verdict = tally(met)
    return verdict, f"{sum(met)} of {len(met)} controllers stay stable and track", rows


def twin_section(o: Outcome) -> list[str]:
    """The report's section (every number from the twin's runs)."""
    if "twin" not in o.store.plan.sets:
        return ["Not run."]
    verdict, summary, rows = claim_finding(o)
    t_end = o.store.plan.run_of("twin", TWIN_CASES[0]).scenario.simulation.t_end
    lag_end = next(o.store.plan.run_of("twin_lag", c).scenario.simulation.t_end
                   for s, c in o.store.plan.index if s == "twin_lag")
    taus = [tau for tau, _, _ in _taus(o, *LAG_CASES[0])]
    lines = [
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
                        rows), "",
        "### The rotor lag each controller survives", "",
        f"A first-order lag tau on O(sat(u)) (`plant.rotor.model = \"lag\"`) instead of the motor "
        f"model, from 0 to {max(taus):g} s; "
        f"runs to t = {lag_end:g} s. Cells: tracking RMS after Tf (pitch / yaw), or when the run "
        f"diverged. The largest lag counts only if every smaller lag of the sweep was survived "
        f"too. The measured step's first-order fit is tau = 0.177 s (docs/twin.md).", "",
    ]
    lag_rows = []
    for case, form in LAG_CASES:
        rows_ = _taus(o, case, form)
        stable, tracks = _largest(rows_)
        lag_rows.append((_label(case, form), *(_rms(m) for _, m, _ in rows_), stable, tracks))
    lines += [*markdown_table(("controller", *(f"tau = {t:g} s" for t in taus),
                               "largest stable", "largest tracking"), lag_rows), "",
              f"Figure: `{FIGURE}.png`.", "", "### Gains that survive the measured lag", ""]
    points = _gain_points(o)
    grid = {k: sorted({getattr(g, k) for g in points}, reverse=True) for k in ("c1", "c2", "P")}
    lines += [f"A sweep on the batch runner over c1 in {grid['c1']}, c2 in {grid['c2']} and a "
              f"factor on the observer's P11, P12, P21, P22 in {grid['P']} (the V.B values are "
              f"c1 = 18, c2 = 19, factor 1), each controller on the twin (motor model), to "
              f"t = {lag_end:g} s. Stable: inside the bounds to the end; tracks: RMS after Tf "
              f"within {FAILED_FRACTION:.0%} of the amplitude. Cost: the larger channel's tracking "
              "RMS after Tf over its amplitude.", ""]
    best = best_gains(o)
    no_lag = {cf: next((m for tau, m, _ in _taus(o, *cf) if tau == 0.0), None) for cf in GAIN_CASES}
    rows = []
    for cf in GAIN_CASES:
        pts = [g for g in points if (g.case, g.form) == cf]
        b = best[cf]
        ref = no_lag[cf]
        ref_cost = "-" if ref is None or ref.get("diverged") else _rms(ref)
        rows.append((_label(*cf), f"{sum(g.stable for g in pts)} of {len(pts)}",
                     f"{sum(g.tracks for g in pts)} of {len(pts)}",
                     "none" if b is None else f"c1 = {b.c1:g}, c2 = {b.c2:g}, P x {b.P:g}",
                     "-" if b is None else _rms({"tracking_rms_post": b.rms}),
                     "-" if b is None else f"{b.cost:.1%}", ref_cost))
    lines += markdown_table(("controller", "stable settings", "tracking settings",
                             "least-cost stable setting", "its tracking RMS after Tf",
                             "its cost", "V.B gains without rotor lag"), rows)
    none_track = [(_label(*cf)) for cf in GAIN_CASES
                  if not any(g.tracks for g in points if (g.case, g.form) == cf)]
    none_stable = [(_label(*cf)) for cf in GAIN_CASES if best[cf] is None]
    lines += [""]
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
    from matplotlib.figure import Figure

    if "twin_lag" not in o.store.plan.sets:
        return []
    fig = Figure(figsize=(7.5, 4.4), dpi=100)
    ax = fig.subplots()
    for k, (case, form) in enumerate(LAG_CASES):
        top = 1.0 * 1.25 ** k  # the diverged runs' row, one per controller
        rows = _taus(o, case, form)
        amp = o.store.plan.run_of("twin", case).scenario.reference.amplitude
        ts = [t for t, m, _ in rows if not m.get("diverged")]
        cs = [max(r / a for r, a in zip(m["tracking_rms_post"], amp)) for _, m, _ in rows
              if not m.get("diverged")]
        line, = ax.plot(ts, cs, "o-", label=_label(case, form))
        bad = [t for t, m, _ in rows if m.get("diverged")]
        ax.plot(bad, [top] * len(bad), "x", color=line.get_color(), ms=9)
    ax.axhline(FAILED_FRACTION, color="k", lw=0.8, ls="--")
    ax.axvline(0.177, color="grey", lw=0.8, ls=":")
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
