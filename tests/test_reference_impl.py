"""The Rust closed loop against the independent numpy reference.

``tests/reference_impl.py`` is a second transcription of docs/model.md,
written without looking at the Rust core. Both integrate the same ODE with
the same classical RK4 step in double precision, so their trajectories may
differ only by floating-point round-off (summation order, libm ulps),
propagated through the closed loop. Any larger difference is a disagreement
about the model -- check the reference against docs/model.md first.

The scenarios are ``case_b_proposed`` shortened to 2 s (one to 0.9 s), plus variations
that switch each option of docs/model.md over 0.4 s at dt = 0.5 ms; most put the fault inside the
horizon (fault.Tf = 1 s, 0.2 s in the variations), where the loop is most sensitive. The measured-signal
variants start from the ``*_measured`` presets (regressor estimator, nominal
dead zone, innovation errors) and the sensor variants switch on rounding and
noise. The fault-event variants put Tf on, next to and between the step
instants (docs/model.md "Integration"); the ``preset_*`` cases run Case B
(proposed, comparison) and Case C (no compensation) with the settings of the
project's issue (PRESET_SETTINGS). The divergence cases stop on each bound of
docs/model.md "When a run has diverged", and one check runs the reference
with a deliberate error (alpha1' as printed in (45)) to show that the
comparison can fail.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

from reference_impl import (  # noqa: E402
    FAULT_SNAP,
    FaultEvent,
    SplitMix64,
    default_scenario,
    simulate_reference,
)

# --------------------------------------------------------------------------
# tolerances
# --------------------------------------------------------------------------
#: Relative tolerance for the states x, x_hat, y_f and the estimates
#: lambda_hat, zeta_hat: max |rust - ref| over the run, per column, divided by
#: max |ref| of that column. Both sides are the same RK4 in double precision;
#: only round-off differs (summation order, the "fast" exp, libm ulps), and
#: the closed loop propagates it. Measured against the Rust core on the cases
#: below: <= 5e-14 in general, <= 1e-12 with the regressor estimator, 3e-11 in
#: the most sensitive case (the preset_* cases: dt = 1 ms, (53) with the
#: printed sign, across the fault). The loop can amplify round-off
#: exponentially: in measured_sensor_noise_resolution_fault a 1e-15
#: perturbation of x_hat0 grows e-fold every ~10 ms after ~0.45 s, in the
#: reference on its own as against Rust (1.8e-8 at 0.6 s), hence that case's
#: shorter horizon. 1e-9 keeps a margin of ~30 on the worst case and is still
#: >= 250 times below the smallest effect of any option exercised here
#: (alpha1_iterations = 1 and h_law = "printed" move x by ~3e-7 and ~5e-7;
#: most options by >= 1e-2).
RTOL_STATE = 1e-9

#: Relative tolerance for u and u_applied (same measure). The control is the
#: state times large gains (c1 c2 B^-1 ~ 4e4 V/rad, and 1/filter_tau), and at
#: the fault step it peaks at ~1e3 V, so round-off in the state shows in u
#: magnified. Measured against the Rust core: <= 5e-12 at dt = 0.1 ms, 1.9e-9
#: in the preset_* cases (dt = 1 ms, at the fault step). 1e-7 keeps a margin
#: of ~50 there and stays 30 times below the smallest option effect on u
#: (~3e-6).
RTOL_CONTROL = 1e-7

#: t and x_d are functions of time only: record times may differ in the last
#: bits (k*dt against i*record_dt).
RTOL_TIME = 1e-12

#: Column scale floor, so that an identically-zero column is compared absolutely.
SCALE_FLOOR = 1e-12

#: The Case B comparison runs over 2 s (fault at 1 s); the option variants
#: over 0.4 s (fault at 0.2 s), which crosses the fault as well: the horizon
#: their assertions need, since each option moves the run by at least ten
#: times the tolerances within it (test_each_option_acts_within_its_horizon;
#: the weakest, alpha1_iterations = 1 and h_law = "printed", by 1.05e-5 in x
#: and 1.5e-4 in u at 0.4 s with DT_VARIANT, 1e4 times the tolerances).
#: A case that sets simulation.t_end keeps its horizon and fault time (see
#: _scenario).
T_END = 2.0
T_END_VARIANT = 0.4
TF_VARIANT = 0.2
#: The option variants step at dt = 0.5 ms (the presets' 0.1 ms in the two
#: full-horizon cases and the cases that set their own horizon, 1 ms in the
#: preset_* cases). An option's transcription is the same code at any step,
#: and the agreement does not depend on it: the worst case's error is 4e-5
#: of its tolerance at 0.5 ms as at 0.1 ms (comparison_measured_fault; the
#: others 1e-6 to 2e-5), and every option still moves the run by ten times
#: the tolerances (test_each_option_acts_within_its_horizon). It costs a
#: fifth of the reference's steps.
DT_VARIANT = 5e-4
FAULT = {"fault.Tf": 1.0}
#: These two take over 10 s each (the numpy reference integrates 20 000 RK4
#: steps of both 256-node networks): Case B as configured, before and across
#: the fault, over the 2 s their comparison is stated for.
FULL_HORIZON = ("proposed", "proposed_fault")

SIGNAL_RTOL = {
    "t": RTOL_TIME,
    "x_d": RTOL_TIME,
    "x": RTOL_STATE,
    "x_hat": RTOL_STATE,
    "y_f": RTOL_STATE,
    "lambda_hat": RTOL_STATE,
    "zeta_hat": RTOL_STATE,
    "u": RTOL_CONTROL,
    "u_applied": RTOL_CONTROL,
}


def _explicit_observer_centres(nodes: int = 256) -> list[list[float]]:
    """Fixed scattered centres in the observer's default box (docs/model.md
    "RBF networks": half_range = [0.4, 0.4, 0.5, 0.5])."""
    rng = np.random.default_rng(2024)
    c = rng.uniform(-1.0, 1.0, (nodes, 4)) * np.array([0.4, 0.4, 0.5, 0.5])
    return c.tolist()


def _aero2_overrides(heli) -> dict:
    """plant = model = heli.PlantParams.aero2()."""
    import dataclasses

    p = dataclasses.asdict(heli.PlantParams.aero2())
    out = {}
    for section in ("plant", "model"):
        for k, v in p.items():
            out[f"{section}.{k}"] = v
    return out


#: A model dead zone that differs from the true one in every parameter.
_MODEL_DEAD_ZONE = {
    "model_dead_zone.br": [1.4, 1.6],
    "model_dead_zone.bl": [1.5, 1.3],
    "model_dead_zone.hr": [0.45, 0.55],
    "model_dead_zone.hl": [-0.35, -0.5],
}

#: The measured form over 0.8 s with the fault at 0.3 s: the regressor
#: estimator gets 0.5 s after the fault (lambda_hat goes down to ~0.35).
MEASURED_FAULT = {"simulation.t_end": 0.8, "fault.Tf": 0.3}

#: The observer fed the raw command (the plant gets the clipped one): a loop
#: that runs away.
_COMMAND_SATURATION = {
    "observer.dead_zone_signal": "command",
    "saturation.enabled": True,
    "saturation.limit": [24.0, 20.0],
}

#: Aero 2 encoder resolution (2 pi / 2048 rad) on pitch, 1 mrad on yaw.
_RESOLUTION = [2.0 * math.pi / 2048.0, 1e-3]

#: The settings under which the project's issue requires Case B (proposed,
#: comparison) and Case C (without compensation) to match the reference: the
#: default grids (spelled out, so that a change of the defaults does not
#: change this check), (53) with the printed sign, two passes of the algebraic
#: loop, dt = record_dt = 1 ms. The fault is moved from the presets' 10 s to
#: FAULT (1 s) and the run stopped at T_END (2 s), which keeps the numpy side
#: at ~1.5 s a case; the full 12 s (fault at 10 s) agrees as closely (x
#: <= 2e-12, u <= 1e-10) at ~8 s a case. Two passes against the default three
#: move x by only ~7e-9 here (u by ~5e-7).
PRESET_SETTINGS = {
    "rbf.observer.layout": "grid",
    "rbf.observer.half_range": [0.4, 0.4, 0.5, 0.5],
    "rbf.observer.width": 0.4,
    "rbf.controller.layout": "grid",
    "rbf.controller.half_range": [0.2, 0.2, 0.25, 0.25, 0.2, 0.2, 0.25, 0.25],
    "rbf.controller.width": 0.7,
    "controller.c2_sign": "printed",
    "controller.alpha1_iterations": 2,
    "simulation.dt": 1e-3,
    "simulation.record_dt": 1e-3,
    "simulation.t_end": T_END,
    **FAULT,
}

#: name -> overrides of case_b_proposed (dotted keys of docs/scenario.md),
#: a callable heli -> overrides, or a pair (preset name, overrides).
CASES = {
    "proposed": {},
    "proposed_fault": FAULT,
    "comparison": {"controller.kind": "comparison"},
    "comparison_fault": {"controller.kind": "comparison", **FAULT},
    "no_fault_compensation_fault": {"controller.kind": "no_fault_compensation", **FAULT},
    "c2_sign_printed": {"controller.c2_sign": "printed"},
    "c2_sign_printed_fault": {"controller.c2_sign": "printed", **FAULT},
    "h_law_printed_fault": {"observer.h_law": "printed", **FAULT},
    "alpha1_filter": {"controller.alpha1_dot": "filter"},
    "alpha1_filter_fault": {"controller.alpha1_dot": "filter", **FAULT},
    "alpha1_one_iteration_fault": {"controller.alpha1_iterations": 1, **FAULT},
    "estimated_signals_fault": {
        "observer.e_pos": "innovation",
        "observer.e_vel": "zero",
        "observer.dead_zone_signal": "command",
        "controller.e5": "zero",
        "controller.network_input": "estimate",
        **FAULT,
    },
    "z1_truth_saturation_fault": {
        "controller.z1": "truth",
        "saturation.enabled": True,
        "saturation.limit": [24.0, 20.0],
        **FAULT,
    },
    # 55 diagonal nodes with the widths of the Section V presets
    "rbf55_diagonal_no_dead_zone_fault": {
        "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal",
        "rbf.controller.layout": "diagonal",
        "rbf.observer.width": 0.8,
        "rbf.controller.width": 1.4,
        "dead_zone.enabled": False,
        **FAULT,
    },
    "mismatch_explicit_centres_fault": {
        "plant.uncertainty": 0.05,
        "model.Dpp": 0.009,
        "model.Kpp": 0.0012,
        "rbf.observer.layout": "explicit",
        "rbf.observer.centres": _explicit_observer_centres(),
        "rbf.observer.width": 0.8,
        "rbf.controller.width": 1.2,
        "simulation.x0": [0.05, -0.05, 0.2, -0.3],
        "observer.x_hat0": [0.02, 0.0, 0.0, 0.1],
        "observer.h0": 1.1,
        "controller.zeta0": 0.8,
        "reference.offset": [0.1, -0.1],
        "reference.phase": [0.3, 0.0],
        "reference.omega": [1.5, 0.7],
        "fault.lam": [0.7, 0.8],
        "fault.Tf": 1.0,
    },
    "comparison_omega0_fault": {
        "controller.kind": "comparison",
        "controller.omega0": 0.5,
        "controller.d1": 0.1,
        **FAULT,
    },
    # libm's exp on the direct path (on the grids every factor is libm's
    # whatever rbf.exp says): 55 diagonal nodes, as in Section V
    "libm_exp_fault": {"rbf.exp": "libm", "rbf.nodes": 55, "rbf.observer.layout": "diagonal",
                       "rbf.controller.layout": "diagonal", "rbf.observer.width": 0.8,
                       "rbf.controller.width": 1.4, **FAULT},
    # the wind of docs/wind.md: gusts and a steady part, the grid 10 steps
    "wind_gusts_fault": {"disturbance.kind": "gusts", "disturbance.amplitude": [0.02, 0.03],
                         "disturbance.mean": [0.005, -0.004], "disturbance.seed": 5,
                         "disturbance.sample_dt": 0.01, **FAULT},
    # the observer fed the raw command while the plant gets the clipped one
    # (yaw saturates throughout), over 0.5 s, as the command runs away (it
    # passes 1e3 V at 0.53 s and the default command_limit of 1e6 V at 0.81 s)
    "dead_zone_command_saturation": {**_COMMAND_SATURATION, "simulation.t_end": 0.5},
    "aero2_fault": lambda heli: {**_aero2_overrides(heli), **FAULT},
    # ---- alpha1' (step 10) -------------------------------------------------
    # (45) as printed: z1' = x2 - x_d', without the h_c' y_f and lam terms
    "z1_dot_printed_fault": {"controller.z1_dot": "printed", **FAULT},
    # ... and with e5 = "zero": x1_c' = x_hat2
    "z1_dot_printed_e5_zero_fault": {"controller.z1_dot": "printed",
                                     "controller.e5": "zero", **FAULT},
    # y_f' from the observer: x1_c' = x_hat2 + P1 nu
    "yf_dot_observer_fault": {"controller.yf_dot": "observer", **FAULT},
    # h_c' of the regressor (projection) with the observer's y_f'
    "yf_dot_observer_measured_fault": ("case_b_proposed_measured", {
        "controller.yf_dot": "observer", **FAULT}),
    "yf_dot_x_hat2_fault": {"controller.yf_dot": "x_hat2", **FAULT},
    # ---- the fault time as an event of the RK4 grid ("Integration") ---------
    # Tf strictly inside the step (0.1, 0.1001): two RK4 steps of dt/2
    "fault_off_grid": {"simulation.t_end": 0.2, "fault.Tf": 0.10005},
    # Tf on the grid: the sample at 0.1 is healthy, the step from it faulty
    "fault_on_grid": {"simulation.t_end": 0.2, "fault.Tf": 0.1},
    # Tf within 1e-9 dt below the step instant 0.1: snapped to it (the record
    # at t = 0.1 is healthy, where t > Tf would call it faulty)
    "fault_snapped": {"simulation.t_end": 0.2, "fault.Tf": 0.1 - 0.3 * FAULT_SNAP * 1e-4},
    # ---- the presets with the settings of the project's issue ---------------
    "preset_case_b_proposed": ("case_b_proposed", PRESET_SETTINGS),
    "preset_case_b_comparison": ("case_b_comparison", PRESET_SETTINGS),
    "preset_case_c_no_compensation": ("case_c_no_compensation", PRESET_SETTINGS),
    # ---- the measured-signal options -------------------------------------
    "e_vel_innovation_fault": {"observer.e_vel": "innovation", **FAULT},
    "dead_zone_nominal_fault": {"observer.dead_zone_signal": "nominal",
                                **_MODEL_DEAD_ZONE, **FAULT},
    # the regressor estimator (with its rate limit, projection at lam_max = 1)
    "measured_fault": ("case_b_proposed_measured", MEASURED_FAULT),
    # no rate limit: lambda_hat hits the floor lam_min right after the fault,
    # where the projection and the anti-windup term act
    # To Tf + 2 ms: after the fault the unlimited law and the measured form's
    # alpha1' (yf_dot = "x_hat2", with h_c') make a chaotic loop (commands of
    # 1e5 V), which no two implementations can follow to 1e-9 for longer: at
    # Tf + 2 ms x agrees to 5e-11 and u to 2e-9 (lambda_hat is down to 0.53),
    # 1 ms later they have parted by 6e-8 and 3e-7
    "measured_no_rate_limit_fault": ("case_b_proposed_measured",
                                     {"estimator.rate_limit": 0.0, "fault.Tf": 0.3, "simulation.t_end": 0.302}),
    # other estimator gains and bounds (lambda_hat starting at 0.9), the
    # stiffness term k, a wrong model dead zone and saturation in O_nom
    "measured_estimator_options_fault": ("case_b_proposed_measured", {
        "observer.h0": 1.0 / 0.9,
        "estimator.lam_max": 0.95,
        "estimator.lam_min": 0.3,
        "estimator.omega_f": 8.0,
        "estimator.gamma": 60.0,
        "estimator.kappa": 0.5,
        "estimator.rate_limit": 3.0,
        "estimator.antiwindup_tau": 0.02,
        "saturation.enabled": True,
        "saturation.limit": [24.0, 20.0],
        "plant.Ksp": 0.01,
        "model.Ksp": 0.01,
        **_MODEL_DEAD_ZONE,
        **FAULT,
    }),
    # the estimator is off with no_fault_compensation (h_hat stays at h0)
    "measured_no_fault_compensation_fault": ("case_b_proposed_measured", {
        "controller.kind": "no_fault_compensation", **FAULT}),
    "comparison_measured_fault": ("case_b_comparison_measured", FAULT),
    # the sensors
    "sensor_resolution_fault": {"sensor.resolution": _RESOLUTION, **FAULT},
    "sensor_noise_fault": {"sensor.noise": [1e-3, 2e-3], "sensor.seed": 12345, **FAULT},
    # ... in the measured form; phi of the regressor takes O_obs, here the true
    # dead zone, not the (different) model dead zone. Over 0.5 s: this loop
    # amplifies round-off exponentially after ~0.45 s (see RTOL_STATE)
    "measured_sensor_noise_resolution_fault": ("case_b_proposed_measured", {
        "simulation.t_end": 0.5,
        "fault.Tf": 0.3,
        "observer.dead_zone_signal": "truth",
        **_MODEL_DEAD_ZONE,
        "sensor.noise": [5e-4, 1e-3],
        "sensor.resolution": _RESOLUTION,
        "sensor.seed": 7,
        **FAULT,
    }),
}

#: Cases where the regressor estimator must actually move: min lambda_hat of
#: the reference below this (lambda_hat starts at 1; the fault is 0.6).
LAMBDA_MOVES = {
    "measured_fault": 0.7,
    "measured_no_rate_limit_fault": 0.7,
    "comparison_measured_fault": 0.7,
}


@pytest.fixture(scope="module")
def heli():
    import heli

    return heli


def _scenario(heli, case):
    overrides = CASES[case]
    preset = "case_b_proposed"
    if isinstance(overrides, tuple):
        preset, overrides = overrides
    if callable(overrides):
        overrides = overrides(heli)
    if case in FULL_HORIZON or "simulation.t_end" in overrides:
        # a case that sets its own horizon keeps its fault time too
        horizon = {"simulation.t_end": T_END}
    else:
        horizon = {"simulation.t_end": T_END_VARIANT, "simulation.dt": DT_VARIANT}
        if overrides.get("fault.Tf") == FAULT["fault.Tf"]:
            overrides = {**overrides, "fault.Tf": TF_VARIANT}
    # The reference is the plain fixed-step RK4 of docs/model.md, across the
    # actuator's corners; their location is checked by the core's own order
    # tests (crates/heli_core/tests/events.rs).
    return heli.preset(preset).with_({**horizon, **ACROSS_CORNERS, **overrides})


ACROSS_CORNERS = {"simulation.corner_events": False}


def _relative_errors(actual, expected) -> np.ndarray:
    """max_k |actual - expected| / max_k |expected|, per column."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, (actual.shape, expected.shape)
    a2 = actual.reshape(len(actual), -1)
    e2 = expected.reshape(len(expected), -1)
    scale = np.maximum(np.max(np.abs(e2), axis=0), SCALE_FLOOR)
    return np.max(np.abs(a2 - e2), axis=0) / scale


def _disagreements(result, ref, n: int) -> tuple[list[str], list[str]]:
    """Compare the n records of a heli Result with the reference's, signal by
    signal at SIGNAL_RTOL: (failures, the full report)."""
    failures = []
    report = []
    for name, rtol in SIGNAL_RTOL.items():
        actual = np.asarray(getattr(result, name), dtype=float)
        assert actual.shape[0] == n, f"{name}: {actual.shape[0]} records, expected {n}"
        assert np.all(np.isfinite(actual)), f"{name} is not finite"
        err = _relative_errors(actual, ref[name])
        report.append(f"{name}: {np.array2string(err, precision=2)}")
        if np.any(err > rtol):
            k = int(np.argmax(np.max(np.abs(np.asarray(actual).reshape(n, -1)
                                            - ref[name].reshape(n, -1)), axis=1)))
            failures.append(f"{name}: relative error {np.array2string(err, precision=2)} "
                            f"> {rtol:g} (worst at t = {ref['t'][k]:.4f})")
    return failures, report


_REFERENCE_RUNS: dict = {}


def _reference(heli, case):
    """(scenario, reference run) of a case, each run once per session."""
    if case not in _REFERENCE_RUNS:
        scenario = _scenario(heli, case)
        _REFERENCE_RUNS[case] = (scenario, simulate_reference(scenario.to_dict()))
    return _REFERENCE_RUNS[case]


@pytest.mark.parametrize("case", list(CASES))
def test_rust_matches_reference(heli, case):
    scenario, ref = _reference(heli, case)
    result = heli.simulate(scenario)

    assert result.status == "ok" and ref["divergence"] is None, (
        result.divergence, ref["divergence"])
    sim = scenario.to_dict()["simulation"]
    n = int(round(sim["t_end"] / sim["record_dt"])) + 1
    failures, report = _disagreements(result, ref, n)
    assert not failures, "\n".join(failures + ["all:"] + report)
    if case in LAMBDA_MOVES:
        assert np.min(ref["lambda_hat"]) < LAMBDA_MOVES[case], (
            f"the estimator hardly moves: min lambda_hat = {np.min(ref['lambda_hat']):.3f}")


#: Cases whose comparison is not of an option: the fault's place in a step
#: (docs/model.md "Integration"), and rbf.exp, which moves round-off only.
NOT_AN_OPTION = ("proposed", "fault_off_grid", "fault_on_grid", "fault_snapped", "libm_exp_fault")
#: An option acts when it moves x or u by this factor times their tolerances.
ACTS_FACTOR = 10.0


def _without_the_option(heli, case):
    """The case's scenario without its option: the same preset, horizon and
    fault time; for a case whose option is the fault itself, the fault moved
    past the end of the run."""
    scenario = _scenario(heli, case)
    overrides = CASES[case]
    preset = overrides[0] if isinstance(overrides, tuple) else "case_b_proposed"
    timing = {"simulation.t_end": scenario.simulation.t_end, "fault.Tf": scenario.fault.Tf}
    base = heli.preset(preset).with_({**ACROSS_CORNERS, **timing})
    if base.to_dict() == scenario.to_dict():
        base = base.with_({"fault.Tf": timing["simulation.t_end"] + 1.0})
    return scenario, base


@pytest.mark.parametrize("case", [c for c in CASES if c not in NOT_AN_OPTION])
def test_each_option_acts_within_its_horizon(heli, case):
    """The horizons are short, so each comparison must show it could fail:
    within its horizon, the case's option moves x or u (Rust against Rust) by
    ACTS_FACTOR times the tolerances of test_rust_matches_reference."""
    scenario, base = _without_the_option(heli, case)
    a, b = heli.simulate(scenario), heli.simulate(base)
    n = min(len(a.t), len(b.t))
    moved = {name: float(np.max(_relative_errors(np.asarray(getattr(a, name))[:n],
                                                 np.asarray(getattr(b, name))[:n])))
             for name in ("x", "u")}
    assert moved["x"] > ACTS_FACTOR * RTOL_STATE or moved["u"] > ACTS_FACTOR * RTOL_CONTROL, moved


#: name -> (overrides of case_b_proposed, the bound that stops the run), one
#: per bound of docs/model.md "When a run has diverged" (but non_finite), each
#: broken after a few records (none at t = 0, where u is ~300 V already).
DIVERGENCE_CASES = {
    # theta = 0.28 sin t reaches 0.1 at ~0.37 s
    "envelope_pitch": ({"simulation.t_end": 0.5, "simulation.envelope.pitch": 0.1},
                       "simulation.envelope.pitch"),
    "envelope_yaw_error": ({"simulation.t_end": 0.1, "simulation.envelope.yaw_error": 1e-3},
                           "simulation.envelope.yaw_error"),
    "envelope_rate": ({"simulation.t_end": 0.1, "simulation.envelope.rate": 0.2},
                      "simulation.envelope.rate"),
    # the run-away loop: 1e3 V at 0.53 s (the default 1e6 V at 0.81 s)
    "command_limit": ({**_COMMAND_SATURATION, "simulation.t_end": 0.6, "simulation.command_limit": 1e3},
                      "simulation.command_limit"),
    # ... with the envelope off and a low limit: a controller state at 0.12 s
    "controller_state": ({**_COMMAND_SATURATION, "simulation.t_end": 0.2,
                          "simulation.envelope.enabled": False,
                          "simulation.divergence_limit": 5.0},
                         "simulation.divergence_limit"),
}

#: Rust names a controller state's bound "<field> (controller state)" and
#: gives no value there (docs/model.md: "the reason (the bound's field) and
#: the value"); the reference follows docs/model.md.
_CONTROLLER_STATE = " (controller state)"


@pytest.mark.parametrize("case", list(DIVERGENCE_CASES))
def test_rust_matches_reference_divergence(heli, case):
    """Both stop at the same sample, for the same bound and value, with the
    same records before it."""
    overrides, reason = DIVERGENCE_CASES[case]
    scenario = heli.preset("case_b_proposed").with_({**ACROSS_CORNERS, **overrides})
    result = heli.simulate(scenario)
    ref = simulate_reference(scenario.to_dict())

    d = ref["divergence"]
    assert d is not None and d["reason"] == reason, d
    assert result.status == "diverged", result.metrics
    m = result.metrics
    assert m["t_diverged"] == pytest.approx(d["t"], rel=RTOL_TIME), (m, d)
    if m["diverged_reason"] == reason + _CONTROLLER_STATE:
        assert m["diverged_value"] is None, m
    else:
        assert m["diverged_reason"] == reason, m
        value_rtol = RTOL_CONTROL if reason == "simulation.command_limit" else RTOL_STATE
        assert m["diverged_value"] == pytest.approx(d["value"], rel=value_rtol), (m, d)
    n = len(ref["t"])
    assert n > 1, "diverged at the first record"
    failures, report = _disagreements(result, ref, n)
    assert not failures, "\n".join(failures + ["all:"] + report)


#: The deliberate error: the reference with alpha1' as printed in (45)
#: (z1_dot = "printed") against Rust's default "consistent" must differ by at
#: least this factor times the tolerance (measured: x by 0.12 and u by 0.72
#: relative over the 0.4 s run with the fault at 0.2 s at DT_VARIANT, 1e8 and
#: 7e6 times RTOL_STATE and RTOL_CONTROL).
DELIBERATE_ERROR_FACTOR = 1e6


def test_reference_detects_a_deliberate_error(heli):
    """The comparison can fail: a reference run with a model error (z1_dot =
    "printed", against the default "consistent") disagrees with Rust far
    beyond the tolerances."""
    scenario, ref = _reference(heli, "z1_dot_printed_fault")
    assert scenario.to_dict()["controller"]["z1_dot"] == "printed"
    result = heli.simulate(scenario.with_({"controller.z1_dot": "consistent"}))
    err = {name: np.max(_relative_errors(getattr(result, name), ref[name]))
           for name in ("x", "u")}
    assert err["x"] > DELIBERATE_ERROR_FACTOR * RTOL_STATE, err
    assert err["u"] > DELIBERATE_ERROR_FACTOR * RTOL_CONTROL, err


#: Defaults stated in docs/model.md for the newer fields, checked by value in
#: the reference's defaults (the comparison with the preset below then covers
#: the preset as well).
DOCUMENTED_DEFAULTS = {
    "controller.z1_dot": "consistent",
    "controller.yf_dot": "truth",
    "simulation.command_limit": 1e6,
    "simulation.envelope.enabled": True,
    "simulation.envelope.pitch": 0.86,
    "simulation.envelope.yaw_error": math.pi,
    "simulation.envelope.rate": 20.0,
    "simulation.max_steps": 1e8,
    "rbf.observer.half_range": [0.4, 0.4, 0.5, 0.5],
    "rbf.observer.width": 0.4,
    "rbf.controller.half_range": [0.2, 0.2, 0.25, 0.25] * 2,
    "rbf.controller.width": 0.7,
}


def test_reference_matches_documented_defaults(heli):
    """The reference's hand-built defaults are case_b_proposed's (so the
    heli-free tests below run the same scenario), including the fields of
    DOCUMENTED_DEFAULTS at their documented values."""
    preset = heli.preset("case_b_proposed").to_dict()
    mine = default_scenario()
    for key, value in DOCUMENTED_DEFAULTS.items():
        node = mine
        for part in key.split("."):
            node = node[part]
        assert node == value, f"{key}: {node!r} != {value!r} (docs/model.md)"

    def compare(a, b, path):
        if isinstance(b, dict):
            assert set(a) == set(b), f"{path}: keys {sorted(set(a) ^ set(b))}"
            for k in b:
                compare(a[k], b[k], f"{path}.{k}" if path else k)
        elif isinstance(b, (bool, str)):
            assert a == b, f"{path}: {a!r} != {b!r}"
        else:
            a_arr = np.asarray(a, dtype=float)
            b_arr = np.asarray(b, dtype=float)
            if a_arr.ndim == 0 and b_arr.ndim == 1:  # broadcast scalar
                a_arr = np.full(b_arr.shape, float(a_arr))
            assert a_arr.shape == b_arr.shape, f"{path}: {a!r} != {b!r}"
            assert np.allclose(a_arr, b_arr, rtol=1e-15, atol=0.0), f"{path}: {a!r} != {b!r}"

    compare({k: v for k, v in preset.items() if k not in ("name", "description")},
            {k: v for k, v in mine.items() if k not in ("name", "description")}, "")


# --------------------------------------------------------------------------
# the reference on its own (no heli needed)
# --------------------------------------------------------------------------
def test_reference_sampled_mode_not_implemented():
    with pytest.raises(NotImplementedError):
        simulate_reference(default_scenario(**{**ACROSS_CORNERS, "simulation.mode": "sampled",
                                               "simulation.t_end": 0.01}))


def test_reference_smoke():
    """0.2 s of case_b_proposed: finite, shaped as documented, and tracking."""
    out = simulate_reference(default_scenario(**{**ACROSS_CORNERS, "simulation.t_end": 0.2}))
    n = 201
    shapes = {"t": (n,), "x": (n, 4), "x_hat": (n, 4), "x_d": (n, 2), "u": (n, 2),
              "u_applied": (n, 2), "y_f": (n, 2), "lambda_hat": (n,), "zeta_hat": (n,)}
    for name, shape in shapes.items():
        assert out[name].shape == shape, name
        assert np.all(np.isfinite(out[name])), name
    np.testing.assert_allclose(out["t"], np.arange(n) * 1e-3, rtol=0, atol=1e-15)
    assert out["t"][-1] == pytest.approx(0.2)
    # tracking error stays within a few mrad from rest on x_d = [0.28, 0.33] sin t
    assert np.max(np.abs(out["x"][:, :2] - out["x_d"])) < 5e-3
    # the observer follows the plant
    assert np.max(np.abs(out["x_hat"] - out["x"])) < 1e-3
    # healthy sensor: y_f = x1, lambda_hat stays near 1
    np.testing.assert_array_equal(out["y_f"], out["x"][:, :2])
    assert np.max(np.abs(out["lambda_hat"] - 1.0)) < 1e-2
    # u_applied is the dead zone of u (8)
    u, ua = out["u"], out["u_applied"]
    expected = np.where(u >= 0.5, 1.5 * (u - 0.5), np.where(u <= -0.4, 1.45 * (u + 0.4), 0.0))
    np.testing.assert_allclose(ua, expected, rtol=1e-15, atol=0)


def test_reference_fault_record():
    """y_f switches to lam x1 strictly after Tf (18); lambda_hat = 1/h_hat."""
    Tf = 0.05
    out = simulate_reference(default_scenario(**{**ACROSS_CORNERS, "simulation.t_end": 0.1, "fault.Tf": Tf}))
    after = out["t"] > Tf + 1e-12
    np.testing.assert_array_equal(out["y_f"][~after], out["x"][~after, :2])
    np.testing.assert_allclose(out["y_f"][after], 0.6 * out["x"][after, :2], rtol=1e-15)
    assert math.isfinite(out["lambda_hat"][-1]) and out["lambda_hat"][-1] < 1.0


def test_reference_fault_event():
    """docs/model.md "Integration": Tf on the step grid, within 1e-9 dt of it
    (snapped), and strictly inside a step (split)."""
    dt = 1e-4
    on = FaultEvent.on_grid(0.1, dt)
    assert (on.k, on.split) == (1000, None)
    assert not on.sample_faulty(1000) and on.sample_faulty(1001)
    assert not on.step_faulty(999) and on.step_faulty(1000)
    assert not any(on.splits(k) for k in (999, 1000, 1001))
    assert FaultEvent.on_grid(0.1 - 0.3 * FAULT_SNAP * dt, dt) == on
    assert FaultEvent.on_grid(0.1 + 0.3 * FAULT_SNAP * dt, dt) == on
    inside = FaultEvent.on_grid(0.10005, dt)
    assert (inside.k, inside.split) == (1000, 0.10005) and inside.splits(1000)
    assert not inside.sample_faulty(1000) and inside.sample_faulty(1001)
    assert not inside.step_faulty(999) and inside.step_faulty(1001)
    never = FaultEvent.on_grid(math.inf, dt)
    assert not never.sample_faulty(10**12) and not never.step_faulty(10**12)


def test_reference_splitmix64_and_box_muller():
    """SplitMix64 against the published reference outputs (Vigna's splitmix64.c),
    and the Box-Muller pairs of docs/model.md are standard normals."""
    assert SplitMix64(0).next() == 0xE220A8397B1DCDAF
    gen = SplitMix64(1234567)
    assert [gen.next() for _ in range(5)] == [
        6457827717110365317, 3203168211198807973, 9817491932198370423,
        4593380528125082431, 16408922859458223821]
    gen = SplitMix64(42)
    g = np.array([gen.normal_pair() for _ in range(20000)])
    assert np.all(np.abs(g.mean(axis=0)) < 0.03)
    assert np.all(np.abs(g.std(axis=0) - 1.0) < 0.03)
    assert abs(np.corrcoef(g.T)[0, 1]) < 0.03


def test_reference_sensor_record():
    """y_f = lam (Q(x1) + n): rounding to the resolution, noise of the given size."""
    q = [1e-3, 2e-3]
    out = simulate_reference(default_scenario(**{**ACROSS_CORNERS, "simulation.t_end": 0.05,
                                                 "sensor.resolution": q}))
    k = np.round(out["y_f"] / q)
    np.testing.assert_allclose(out["y_f"], k * q, rtol=0, atol=1e-15)
    assert np.all(np.abs(out["y_f"] - out["x"][:, :2]) <= 0.5 * np.array(q) + 1e-15)
    sigma = np.array([1e-3, 2e-3])
    out = simulate_reference(default_scenario(**{**ACROSS_CORNERS, "simulation.t_end": 0.05,
                                                 "sensor.noise": sigma.tolist()}))
    n = (out["y_f"] - out["x"][:, :2]) / sigma
    assert np.all(np.abs(n) < 6.0) and np.all(np.std(n, axis=0) > 0.5)
