"""The machine's run sets (docs/ftc-machine.md): every controller, the
paper's two (the V.B gains, oracle form, as the twin's set runs them), the
LQR and PID baselines and the two lag-aware controllers, on what a real
Aero 2 would show. Kind "machine", judged in :mod:`..judging.machine`:

- ``machine``: the twin at the V.B settings (lambda = 0.7, the twin's
  settings of :data:`~heli.config.presets.TWIN`), 30 s;
- ``machine_lag``: a first-order rotor lag from 0 to 0.3 s
  (:data:`.twin.LAG_TAUS`, the twin's lag sweep), to Tf + 6 s;
- ``machine_wind``: the wind sweep's gust amplitudes
  (:data:`.wind.SWEEP_AMPLITUDES`, and three smaller: :data:`WIND_AMPLITUDES`)
  on the twin, to Tf + 6 s;
- ``machine_mc``: a seeded Monte Carlo of :data:`MC_DRAWS` twins, each of
  :data:`MC_KEYS` and the rotor's time constant drawn within +-:data:`MC_SPREAD`
  (the controllers' models stay nominal), to Tf + :data:`MC_AFTER_TF` with RK4
  sub-steps of :data:`MC_DT`;
- ``machine_identified``: the identified twin of a real Aero 2
  (``PlantParams.aero2_identified_twin()``: yaw free, stops on), 30 s.

A run's case label names its controller and point (:func:`.twin.run_label`:
``exp_b_ftc_twin,tau=0.02``, ``...,wind=0.01``, ``...,draw=17``)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ...config import PlantParams, Scenario
from .plan import Plan, Variant, scenario_for
from .twin import LAG_TAUS, QUICK_LAG_TAUS, TWIN_SETTINGS, lag_overrides, run_label
from .wind import QUICK_SWEEP_AMPLITUDES, SWEEP_AMPLITUDES

__all__ = ["SETS", "REPLAYED", "CONTROLLERS", "LAG_AWARE", "IDENTIFIED", "MC_KEYS", "MC_DRAWS", "QUICK_MC_DRAWS",
           "MC_SPREAD", "MC_SEED", "MC_AFTER_TF", "MC_DT", "WIND_AMPLITUDES", "mc_factors", "mc_plant", "base_of",
           "machine_sets"]

#: The run sets, in the report's order.
SETS = ("machine", "machine_lag", "machine_wind", "machine_mc", "machine_identified")
#: The sets whose runs replay their rotors for the current (running/machine.py):
#: the lag sweep's rotors are not the motor model, the Monte Carlo's are
#: judged on tracking, settling and voltage.
REPLAYED = ("machine", "machine_wind", "machine_identified")
#: Every controller of the section (case on the twin), in the tables' order.
CONTROLLERS = ("exp_b_proposed", "exp_b_comparison", "exp_b_lqr", "exp_b_pid", "exp_b_ftc_twin",
               "exp_b_ftlqr_twin")
#: The lag-aware controllers' presets, which carry the twin's settings already.
LAG_AWARE = ("exp_b_ftc_twin", "exp_b_ftlqr_twin")
#: Their presets on the identified twin (their models are its parameter set).
IDENTIFIED = {"exp_b_ftc_twin": "exp_b_ftc_identified", "exp_b_ftlqr_twin": "exp_b_ftlqr_identified"}
#: The parameters the Monte Carlo draws (the rotor's time constant besides).
MC_KEYS = ("Kpp", "Kyy", "Kpy", "Kyp", "Ksp", "Jp", "Jy")
MC_DRAWS, QUICK_MC_DRAWS = 100, 5
MC_SPREAD = 0.2
MC_SEED = 2026
#: The Monte Carlo's horizon after Tf (s): the transient and 3 s after it.
MC_AFTER_TF = 4.0
#: The Monte Carlo's RK4 sub-step (s): 4 per 2 ms sample, as the prototype's
#: twin; against the twin's 1e-4 s it moves a closed loop by ~5e-5 rad, 1/300
#: of the 5 % band it is judged on, for a fifth of the cost.
MC_DT = 5e-4

#: The wind sweep's amplitudes (N m RMS per channel) with three below its
#: first point, where the lag-aware controllers' estimate gives way.
WIND_AMPLITUDES = (0.0, 0.001, 0.002, 0.005, *SWEEP_AMPLITUDES[1:])


def base_of(case: str, horizon: str, quick: bool) -> Scenario:
    """A controller's scenario on the twin at a horizon: the paper's cases and
    the baselines as the twin's set runs them (the twin's settings on their
    Section V presets); the lag-aware presets, which carry them, as they are."""
    settings = {} if case in LAG_AWARE or case in IDENTIFIED.values() else TWIN_SETTINGS
    return scenario_for(case, Variant("", "", settings, "machine", horizon), quick)


def mc_factors(n: int = MC_DRAWS, seed: int = MC_SEED, spread: float = MC_SPREAD) -> np.ndarray:
    """(n, 8) factors, uniform in [1 - spread, 1 + spread]: one per MC_KEYS and
    the rotor's time constant (the prototype's draws for the same seed)."""
    return np.random.default_rng(seed).uniform(1 - spread, 1 + spread, size=(n, len(MC_KEYS) + 1))


def mc_plant(plant: PlantParams, factors: np.ndarray) -> PlantParams:
    """The plant of one draw: each of MC_KEYS scaled, and the rotor's time
    constant by scaling its inertia Jm + J_prop (the speed per volt is kept)."""
    r = plant.rotor
    rotor = dataclasses.replace(r, J_prop=(r.Jm + r.J_prop) * float(factors[-1]) - r.Jm)
    scaled: dict[str, Any] = {k: getattr(plant, k) * float(f) for k, f in zip(MC_KEYS, factors)}
    return dataclasses.replace(plant, rotor=rotor, **scaled)


def machine_sets(out: Plan, keys: dict[str, str], quick: bool) -> None:
    """Add the machine's run sets to the plan (module docstring)."""
    titles = {"machine": "every controller on the twin at the V.B settings, lambda = 0.7",
              "machine_lag": "every controller on the twin with a first-order rotor lag",
              "machine_wind": "every controller on the twin under the wind's gusts",
              "machine_mc": f"every controller on {MC_DRAWS} drawn twins (+-{MC_SPREAD:.0%})",
              "machine_identified": "every controller on the identified twin (yaw free, stops on)"}
    for name in SETS:
        out.sets[name] = Variant(name, titles[name], TWIN_SETTINGS, "machine", "full", cases=())
    identified = {"plant": PlantParams.aero2_identified_twin()}
    for case in CONTROLLERS:
        out.add("machine", case, base_of(case, "full", quick), keys)
        short = base_of(case, "short", quick)
        for tau in (QUICK_LAG_TAUS if quick else LAG_TAUS):
            out.add("machine_lag", run_label(case, "oracle", tau=tau), short.with_(lag_overrides(tau)), keys)
        for a in (QUICK_SWEEP_AMPLITUDES if quick else WIND_AMPLITUDES):
            wind = {"disturbance.kind": "gusts", "disturbance.amplitude": a}
            out.add("machine_wind", run_label(case, "oracle", wind=a), short.with_(wind), keys)
        _monte_carlo(out, keys, case, base_of(case, "full", quick), quick)
        on_identified = (base_of(IDENTIFIED[case], "full", quick) if case in IDENTIFIED
                         else base_of(case, "full", quick).with_(identified))
        out.add("machine_identified", case, on_identified, keys)


def _monte_carlo(out: Plan, keys: dict[str, str], case: str, base: Scenario, quick: bool) -> None:
    """One controller's Monte Carlo runs."""
    t_end = min(base.simulation.t_end, base.fault.Tf + MC_AFTER_TF)
    short = base.with_({"simulation.t_end": t_end, "simulation.dt": MC_DT})
    for j, f in enumerate(mc_factors(QUICK_MC_DRAWS if quick else MC_DRAWS)):
        # replace(): only the plant is converted again (the whole scenario is
        # still validated by the core): a tenth of with_()'s cost, 600 times.
        drawn = dataclasses.replace(short, plant=mc_plant(base.plant, f))
        out.add("machine_mc", run_label(case, "oracle", draw=j), drawn, keys)
