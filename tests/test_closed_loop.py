"""Closed-loop behaviour of the paper's presets, the real-time controller and
divergence reporting. Horizons are shortened (fault at 3 s) to keep the suite fast."""

from __future__ import annotations

import numpy as np
import pytest

import heli

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_closed_loop")

#: A short version of the Section IV runs: fault at 3 s, 8 s in all.
SHORT = {"fault.Tf": 3.0, "simulation.t_end": 8.0}


@pytest.fixture(scope="module")
def proposed() -> heli.Result:
    return heli.simulate(heli.preset("case_b_proposed").with_(SHORT))


def test_result_shapes(proposed: heli.Result) -> None:
    n = 8001
    assert proposed.t.shape == (n,) and proposed.t[-1] == pytest.approx(8.0)
    for name, width in [("x", 4), ("x_hat", 4), ("x_d", 2), ("u", 2), ("u_applied", 2), ("y_f", 2)]:
        assert getattr(proposed, name).shape == (n, width), name
    assert proposed.lambda_hat.shape == proposed.zeta_hat.shape == (n,)
    assert proposed.status == "ok"


def test_observer_is_accurate_before_the_fault(proposed: heli.Result) -> None:
    # After the initial transient (0.5 s), e1, e2 stay below 1 mrad before Tf.
    pre = (proposed.t > 0.5) & (proposed.t <= 3.0)
    assert np.abs(proposed.observer_error[pre, :2]).max() < 1e-3
    assert max(proposed.metrics["observer_rms_pre"][:2]) < 1e-3


def test_lambda_hat_converges_to_lambda_after_the_fault(proposed: heli.Result) -> None:
    lam = proposed.scenario.fault.lam[0]
    # healthy before the fault, lambda after it
    assert np.abs(proposed.lambda_hat[proposed.t <= 3.0] - 1.0).max() < 0.01
    late = proposed.t > 5.0
    assert np.abs(proposed.lambda_hat[late] - lam).max() < 0.02 * lam
    settle = proposed.metrics["lambda_settle_time"]
    assert settle is not None and 0.0 < settle < 2.0


def test_tracking_error_small_and_u_applied_is_the_dead_zone_of_u(proposed: heli.Result) -> None:
    assert max(proposed.metrics["tracking_rms_pre"]) < 5e-3
    dz = proposed.scenario.dead_zone
    u = proposed.u[:, 0]
    expected = np.where(u >= dz.hr[0], dz.br[0] * (u - dz.hr[0]),
                        np.where(u <= dz.hl[0], dz.bl[0] * (u - dz.hl[0]), 0.0))
    np.testing.assert_allclose(proposed.u_applied[:, 0], expected, rtol=1e-15, atol=0)
    # the measurement is lambda x1 after the fault only
    after = proposed.t > 3.0
    np.testing.assert_allclose(proposed.y_f[after], 0.6 * proposed.x[after, :2], rtol=1e-15)
    np.testing.assert_array_equal(proposed.y_f[~after], proposed.x[~after, :2])


def test_without_compensation_tracks_the_biased_trajectory() -> None:
    r = heli.simulate(heli.preset("case_c_no_compensation").with_(SHORT))
    lam = r.scenario.fault.lam[0]
    late = r.t > 6.0
    biased = np.sqrt(np.mean((r.x[late, :2] - r.x_d[late] / lam) ** 2, axis=0))
    true_err = np.sqrt(np.mean((r.x[late, :2] - r.x_d[late]) ** 2, axis=0))
    # x1 -> x_d / lambda: close to the biased trajectory, far from x_d.
    assert np.all(biased < 0.1 * true_err), (biased, true_err)
    assert np.all(r.lambda_hat == 1.0)


def test_a_diverging_run_is_flagged_not_returned_as_numbers() -> None:
    # RK4 is unstable for the observer gain P11 = 500 at dt = 0.01 (500 dt > 2.79).
    s = heli.preset("case_b_proposed").with_(
        {"simulation.dt": 0.01, "simulation.record_dt": 0.01, "simulation.t_end": 5.0})
    r = heli.simulate(s)
    assert r.status == "diverged" and r.diverged
    assert r.metrics["t_diverged"] is not None and r.metrics["t_diverged"] < 5.0
    assert all(r.metrics[name] is None for name in heli.run.result.METRIC_NAMES)
    assert len(r.t) < 501 and np.all(np.isfinite(r.x))
    with pytest.raises(heli.DivergedError, match="diverged at t ="):
        heli.simulate(s, on_divergence="raise")


def test_sampled_mode_at_1khz_stays_close_to_continuous(proposed: heli.Result) -> None:
    s = heli.preset("case_b_proposed").with_({**SHORT, "simulation.mode": "sampled",
                                               "simulation.sample_rate": 1000.0})
    r = heli.simulate(s)
    assert r.status == "ok"
    pre = r.t <= 3.0
    # A 1 kHz zero-order hold costs tracking accuracy but stays within a few mrad.
    assert np.abs(r.tracking_error[pre & (r.t > 0.5)]).max() < 5e-3
    assert abs(r.lambda_hat[-1] - 0.6) < 0.02


def test_realtime_controller_reproduces_the_sampled_simulation() -> None:
    s = heli.preset("case_b_proposed").with_({"fault.Tf": 0.2, "simulation.t_end": 0.5,
                                               "simulation.mode": "sampled",
                                               "simulation.sample_rate": 1000.0})
    r = heli.simulate(s)
    ctl = heli.controller(s)
    assert ctl.needs_truth
    u = np.array([ctl.step(t, tuple(y), truth=tuple(x)) for t, y, x in zip(r.t, r.y_f, r.x)])
    # The same Rust code on the same inputs: identical commands.
    np.testing.assert_array_equal(u, r.u)
    assert ctl.state()["lambda_hat"] == pytest.approx(r.lambda_hat[-1], rel=1e-12)


def test_realtime_controller_errors_are_clear() -> None:
    ctl = heli.controller(heli.preset("case_b_proposed"))
    with pytest.raises(heli.HeliError, match="needs truth"):
        ctl.step(0.0, (0.0, 0.0))
    ctl.step(0.0, (0.0, 0.0), truth=(0.0, 0.0, 0.0, 0.0))
    with pytest.raises(heli.HeliError, match="t must increase"):
        ctl.step(0.0, (0.0, 0.0), truth=(0.0, 0.0, 0.0, 0.0))
    with pytest.raises(heli.HeliError, match="non-finite"):
        ctl.step(0.1, (float("nan"), 0.0), truth=(0.0, 0.0, 0.0, 0.0))
    measured = heli.preset("case_b_proposed").with_({
        "observer.e_pos": "innovation", "observer.e_vel": "zero", "controller.e5": "zero",
        "controller.network_input": "estimate", "controller.yf_dot": "observer"})
    ctl = heli.controller(measured)
    assert not ctl.needs_truth
    assert all(np.isfinite(ctl.step(0.0, (0.0, 0.0))))
    with pytest.raises(heli.HeliError, match="no oracle signal"):
        ctl.step(0.001, (0.0, 0.0), truth=(0.0, 0.0, 0.0, 0.0))


def test_stepping_equals_rolling_out() -> None:
    s = heli.preset("case_b_proposed").with_({"simulation.t_end": 0.01, "simulation.record_dt": 1e-4})
    sim = heli.simulator(s)
    steps = [sim.step() for _ in range(101)]
    r = heli.simulate(s)
    np.testing.assert_array_equal(np.array([st["x"] for st in steps]), r.x)
    np.testing.assert_array_equal(np.array([st["u"] for st in steps]), r.u)


def test_result_save_load_and_xarray(proposed: heli.Result, tmp_path) -> None:
    path = tmp_path / "r.npz"
    proposed.save(path)
    back = heli.load_result(path)
    assert back.scenario == proposed.scenario and back.metrics == proposed.metrics
    for name, a in proposed.arrays().items():
        np.testing.assert_array_equal(getattr(back, name), a)
    ds = proposed.to_xarray()
    assert ds["x_theta"].dims == ("time",) and ds["u"].dims == ("time", "channel")
    np.testing.assert_array_equal(ds["x_psi_dot"].values, proposed.x[:, 3])
    np.testing.assert_array_equal(ds["lambda_hat"].values, proposed.lambda_hat)


def test_fast_exp_and_libm_exp_give_the_same_closed_loop() -> None:
    # The polynomial exp is within 1e-15 of libm's (crates/heli_core/tests/fastexp.rs);
    # across the fault over 2 s the closed loop amplifies that to well below 1e-9.
    # The 55-node diagonal networks take the direct path, where rbf.exp applies.
    base = heli.preset("exp_b_proposed").with_({"fault.Tf": 1.0, "simulation.t_end": 2.0})
    fast, libm = (heli.simulate(base.with_({"rbf.exp": e})) for e in ("fast", "libm"))
    np.testing.assert_allclose(fast.x, libm.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.u, libm.u, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(fast.lambda_hat, libm.lambda_hat, rtol=1e-9)
