"""The LQR and PID baselines (docs/baselines.md): python-control interop
(heli.to_control), the designs against independent solutions, the stored
gains against a fresh design, the nonlinear loops, and both baselines in the
real-time loop on the virtual Aero 2."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import heli
from heli.design.baseline_gains import augmented, bryson_weights, design_lqr, design_pid, with_lqr
from heli.design.control_system import INPUTS, OUTPUTS, STATES, hover, linearise, to_control
from heli.errors import ConfigError
from heli.hardware import VirtualAero2
from heli.realtime import SafetyLimits, load_log, run

import control  # noqa: E402  (the test extra has it: a missing one fails, never skips)

#: K from control.lqr against K = R^-1 B^T S from scipy's Riccati solver:
#: two solvers of one well-conditioned problem agree to ~1e-12 relative.
RICCATI_RTOL = 1e-9
#: python-control's linearize takes forward differences with step 1e-6, so an
#: entry is off by about 1e-6 times the curvature of (1)-(2) (~1 at hover).
LINEARIZE_ATOL = 1e-5
#: Central differences of heli.open_loop with step 1e-6 over one RK4 step:
#: truncation ~1e-12, rounding ~1e-10.
FD_STEP = 1e-6
#: The stored gains are the designs to 6 significant digits.
STORED_RTOL = 5e-6
#: The PID's poles are triple: a perturbation of size eps moves them by
#: ~eps^(1/3), so eig() of rounded matrices agrees to about 1e-4 of |pole|.
TRIPLE_POLE_RTOL = 1e-3


def test_to_control_is_the_plant_with_named_signals() -> None:
    s = heli.preset("exp_b_proposed")
    sys = to_control(s)
    assert isinstance(sys, control.NonlinearIOSystem)
    assert tuple(sys.state_labels) == STATES and tuple(sys.input_labels) == INPUTS
    assert tuple(sys.output_labels) == OUTPUTS
    x, u = np.array([0.1, -0.2, 0.3, 0.4]), np.array([5.0, -3.0])
    # one RK4 step of open_loop is x + dt f(x, u) to first order in dt
    dt = 1e-7
    step = heli.open_loop(s.plant, x, u[None, :], dt)[1]
    np.testing.assert_allclose(sys.dynamics(0.0, x, u), (step - x) / dt, rtol=1e-5)
    np.testing.assert_array_equal(sys.output(0.0, x, u), x[:2])
    # params="model": the Section V model is the paper's set, not the Aero 2
    model = to_control(s, params="model")
    assert not np.allclose(model.dynamics(0.0, x, u), sys.dynamics(0.0, x, u))
    # actuator=True: a command inside the dead zone (8) reaches no rotor
    with_actuator = to_control(s, actuator=True)
    np.testing.assert_array_equal(with_actuator.dynamics(0.0, x, np.array([0.3, -0.3])),
                                  sys.dynamics(0.0, x, np.zeros(2)))
    with pytest.raises(ConfigError, match="params"):
        to_control(s, params="truth")  # type: ignore[arg-type]


def _fd_flow_jacobian(plant: heli.PlantParams, x0: np.ndarray, u0: np.ndarray, h: float):
    """d x(h) / d (x0, u) of one RK4 step of heli.open_loop, central differences."""
    cols = []
    z0 = np.concatenate([x0, u0])
    for k in range(6):
        dz = np.zeros(6)
        dz[k] = FD_STEP
        ends = [heli.open_loop(plant, (z0 + s * dz)[:4], (z0 + s * dz)[None, 4:], h)[1] for s in (1, -1)]
        cols.append((ends[0] - ends[1]) / (2 * FD_STEP))
    return np.column_stack(cols)


@pytest.mark.parametrize("name, params", [("case_b_proposed", "model"), ("exp_b_proposed", "plant")])
def test_linearisation_matches_a_finite_difference_jacobian_of_open_loop(name, params) -> None:
    s = heli.preset(name)
    plant = s.model if params == "model" else s.plant
    x_eq, u_eq = hover(s, params=params)
    # the equilibrium: at rest
    rest = heli.open_loop(plant, x_eq, np.tile(u_eq, (100, 1)), 1e-3)
    assert np.abs(rest).max() < 1e-12
    lin = linearise(s, params=params)
    h = 1e-3
    jac = _fd_flow_jacobian(plant, x_eq, u_eq, h)
    # the flow of x' = A x + B u over h: expm([[A, B], [0, 0]] h)
    m = np.zeros((6, 6))
    m[:4, :4], m[:4, 4:] = lin.A, lin.B
    flow = scipy.linalg.expm(m * h)[:4]
    np.testing.assert_allclose(jac, flow, atol=LINEARIZE_ATOL * h)
    # and the closed form at level hover: -D/J on the rates, -Ksp/J on pitch
    a12 = plant.Jp + plant.m * plant.l**2
    a22 = plant.Jy + plant.m * plant.l**2
    np.testing.assert_allclose(np.diag(lin.A[2:, 2:]), [-plant.Dpp / a12, -plant.Dyy / a22], rtol=1e-6)
    assert lin.A[2, 0] == pytest.approx(-plant.Ksp / a12, abs=LINEARIZE_ATOL)


def test_lqr_gain_matches_scipys_riccati_solution() -> None:
    s = heli.preset("case_b_proposed")
    d = design_lqr(s)
    a, b = augmented(s)
    q, r = bryson_weights(s)
    np.testing.assert_array_equal(d.A, a)
    p = scipy.linalg.solve_continuous_are(a, b, q, r)
    k = np.linalg.solve(r, b.T @ p)
    np.testing.assert_allclose(d.K, k, rtol=RICCATI_RTOL)
    np.testing.assert_allclose(d.S, p, rtol=RICCATI_RTOL)
    # Bryson's rule from the amplitudes and the 24 V range
    e = 0.05 * np.array([0.28, 0.33])
    np.testing.assert_allclose(np.diag(q), 1 / np.concatenate([e, 10 * e, e / 10]) ** 2)
    np.testing.assert_allclose(r, np.eye(2) / 24.0**2)


def test_closed_loop_poles_of_the_linearised_loops() -> None:
    s = heli.preset("case_b_proposed")
    d = design_lqr(s)
    # the linearised loop built with python-control: the augmented plant
    # with every state measured, negative feedback through K
    loop = control.feedback(control.ss(d.A, d.B, np.eye(6), 0), control.ss([], [], [], d.K))
    eig = np.linalg.eigvals(d.A - d.B @ d.K)
    for poles in (loop.poles(), d.poles):
        np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(eig), rtol=1e-9)
    assert eig.real.max() < 0
    # the PID on the whole coupled linearisation: K = D [diag kp | diag kd | diag ki]
    # with D = B(0)^-1 diag(B(0)), every pole at -bandwidth
    p = design_pid(s)
    b0 = d.B[2:4]
    dec = np.linalg.solve(b0, np.diag(np.diag(b0)))
    k = np.hstack([dec @ np.diag(g) for g in (p.kp, p.kd, p.ki)])
    np.testing.assert_allclose(np.linalg.eigvals(d.A - d.B @ k), -10.0, rtol=TRIPLE_POLE_RTOL)


BASELINE_PRESETS = [n for n in heli.presets() if n.endswith(("_lqr", "_pid"))]


def test_the_stored_gains_are_the_designs() -> None:
    assert len(BASELINE_PRESETS) == 8
    for name in BASELINE_PRESETS:
        s = heli.preset(name)
        b = s.baseline
        if s.controller.kind == "lqr":
            np.testing.assert_allclose(b.lqr_k, design_lqr(s).K, rtol=STORED_RTOL, err_msg=name)
        else:
            p = design_pid(s)
            for stored, designed in ((b.kp, p.kp), (b.ki, p.ki), (b.kd, p.kd)):
                np.testing.assert_allclose(stored, designed, rtol=STORED_RTOL, err_msg=name)
        # the design options change the gains: the check above can fail
        assert not np.allclose(design_lqr(s, bandwidth=5.0).K, b.lqr_k, rtol=1e-3)


#: Tracking RMS before the fault over 6 s of Case B (dead zone on): measured
#: 0.29 / 0.25 mrad (LQR), 0.39 / 0.43 mrad (PID) on 16 Dec 2026; the bound
#: leaves about 2x.
NO_FAULT_RMS = 8e-4


@pytest.mark.parametrize("kind", ["lqr", "pid"])
def test_the_nonlinear_loop_tracks_without_fault_and_tracks_xd_over_lambda_after(kind) -> None:
    tf = 6.0
    s = heli.preset(f"case_b_{kind}").with_({"fault.Tf": tf, "simulation.t_end": tf + 1.0 + 4 * math.pi})
    r = heli.simulate(s)
    assert r.status == "ok"
    pre = r.metrics["tracking_rms_pre"]
    print(f"\n{kind}: tracking RMS before Tf {pre}")
    assert max(pre) < NO_FAULT_RMS
    # after the fault it trusts y_f = lambda x1: it tracks x_d / lambda, whose
    # error over two whole periods has RMS |1/lambda - 1| A / sqrt(2)
    late = r.t >= tf + 1.0
    rms = np.sqrt(np.mean(r.tracking_error[late] ** 2, axis=0))
    lam, amp = np.array(s.fault.lam), np.array(s.reference.amplitude)
    np.testing.assert_allclose(rms, (1 / lam - 1) * amp / math.sqrt(2), rtol=0.05)


def test_bad_design_options_name_the_option() -> None:
    s = heli.preset("case_b_proposed")
    for option in ("error_fraction", "bandwidth", "u_max"):
        with pytest.raises(ConfigError) as info:
            design_lqr(s, **{option: 0.0})
        assert info.value.field == option
    with pytest.raises(ConfigError, match="reference.amplitude"):
        design_lqr(s.with_({"reference.amplitude": 0.0}))
    assert with_lqr(s).controller.kind == "lqr"


#: |x1 - x_d| bound before the fault in the real-time loop (Section V
#: settings, 500 Hz): the sampled simulation stays within 0.03 rad (the
#: start-up), the bound leaves room for jitter on a loaded machine.
REALTIME_BOUND = 0.1


@pytest.mark.parametrize("kind", ["lqr", "pid"])
def test_both_baselines_run_in_the_realtime_loop(kind, tmp_path) -> None:
    s = heli.preset(f"exp_b_{kind}").with_({"fault.Tf": 1.0})
    b = VirtualAero2(s, rate_noise=0.01, seed=1)
    safety = SafetyLimits.for_scenario(s, watchdog_s=1.0, overrun_budget=None)
    report = run(s, b, 1.5, 500.0, tmp_path / "run.helilog", safety=safety)
    r = load_log(tmp_path / "run.helilog")
    assert report.reason == "completed" and r.intact
    assert report.truth_source is None  # measured signals only
    assert np.abs(r.tracking_error[r.t <= 1.0]).max() < REALTIME_BOUND
    assert np.abs(r.u_applied).max() <= 24.0
    assert b.last_write == (0.0, 0.0) and b.last_enable is False
