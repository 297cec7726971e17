"""Section V's wind in the plan (docs/wind.md): the run sets with the fan's
gusts (the controllers of Figs. 12-13 and the LQR / PID baselines, the
proposed one in measured form too) and the sweep of the wind amplitude.
Kind "wind"; judged in :mod:`..judging.wind`."""

from __future__ import annotations

from .plan import Plan, Variant, add_set, scenario_for

__all__ = ["WIND_SET", "WIND_MEASURED_SET", "SWEEP_SET", "WIND_CASES", "PROPOSED", "SWEEP_CASES",
           "SWEEP_AMPLITUDES", "QUICK_SWEEP_AMPLITUDES", "sweep_label", "wind_sets"]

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


def sweep_label(case: str, amplitude: float) -> str:
    """The case label of one point of the amplitude sweep."""
    return f"{case},wind={amplitude:g}"


def wind_sets(out: Plan, keys: dict[str, str], quick: bool) -> None:
    """Add the wind sets to a plan: the wind presets to 30 s (oracle and
    measured form), the sweep to Tf + SHORT_AFTER_TF (``--quick``: 3 s, two amplitudes)."""
    add_set(out, keys, Variant(WIND_SET, "Section V settings, simulated, with the fan's wind "
                               "(docs/wind.md)", {}, "wind", "full", cases=WIND_CASES), quick)
    add_set(out, keys, Variant(WIND_MEASURED_SET, "Section V settings, simulated, with the fan's "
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
