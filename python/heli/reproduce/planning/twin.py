"""The twin's run sets (docs/twin.md): the Section V controllers on a virtual
Aero 2 with its measured rotor lag (``PlantParams.aero2_twin``), a sweep over
a first-order rotor lag from 0 to 0.3 s and a sweep of the gains (c1, c2,
the observer's P). Kind "twin", not part of the Section IV audit:

- ``twin``: the Section V settings (55 nodes, lambda = 0.7, +-24 V, the V.B
  gains) sampled at 500 Hz with the Aero 2's encoder quantisation and sensor
  noise, on the twin; the proposed, comparison and no-compensation
  controllers, oracle and measured-signal form;
- ``twin_lag``: the same with ``plant.rotor.model = "lag"`` at each tau of
  :data:`LAG_TAUS` (0: no rotor model), per controller of :data:`LAG_CASES`;
- ``twin_gains``: c1 x c2 x the observer's P scale (:data:`GAIN_GRID`) on the
  twin, per controller of :data:`GAIN_CASES`.

A run's case label names its controller and point (:func:`run_label`), and
:func:`parse_label` reads it back for the judging."""

from __future__ import annotations

import itertools
from typing import Any

from ...config import Scenario
from ...config.presets import TWIN
from .plan import Plan, Variant, scenario_for

__all__ = ["TWIN_CASES", "BASELINE_CASES", "LAG_TAUS", "QUICK_LAG_TAUS", "LAG_CASES", "GAIN_GRID",
           "QUICK_GAIN_GRID", "GAIN_CASES", "TWIN_SETTINGS", "lag_overrides", "gain_overrides",
           "run_label", "parse_label", "twin_sets"]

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


def run_label(case: str, form: str, **values: float) -> str:
    """The case label of one point of a sweep: ``exp_b_proposed_measured,tau=0.02``."""
    return ",".join([f"{case}{'_measured' if form == 'measured' else ''}",
                     *(f"{k}={v:g}" for k, v in values.items())])


def parse_label(label: str) -> tuple[str, str, dict[str, float]]:
    """(case, form, values) of a :func:`run_label`."""
    head, *vals = label.split(",")
    values = {k: float(x) for k, x in (kv.split("=") for kv in vals)}
    form = "measured" if head.endswith("_measured") else "oracle"
    return head.removesuffix("_measured"), form, values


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
            out.add(lag.name, run_label(case, form, tau=tau), base.with_(lag_overrides(tau)), keys)
        if (case, form) not in GAIN_CASES:
            continue
        for c1, c2, p in itertools.product(grid["c1"], grid["c2"], grid["P"]):
            out.add(gains.name, run_label(case, form, c1=c1, c2=c2, P=p),
                    base.with_(gain_overrides(base, c1, c2, p)), keys)
