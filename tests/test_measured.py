"""The measured-signal form (docs/measured-signals.md): which options are
oracle signals, the regressor estimator's convergence where the report says it
converges and its failure where the report says it fails, the sensor model,
validation, and the real-time loop on the virtual Aero 2 with no truth."""

from __future__ import annotations

import math

import numpy as np
import pytest

import heli
from heli.errors import ConfigError
from heli.hardware import VirtualAero2
from heli.realtime import SafetyLimits, load_log, run

SECTION_IV = ("case_1_1", "case_1_2", "case_1_3", "case_2_1", "case_2_2", "case_2_3",
              "case_3_1", "case_3_2", "case_b_proposed", "case_b_comparison",
              "case_c_proposed", "case_c_no_compensation")
#: lambda_hat within this of lambda at the end of a converging run (the 2 %
#: settle band of the metrics is the other check).
FINAL_BAND = 0.01


def short(scenario: heli.Scenario, after_tf: float = 4.0) -> heli.Scenario:
    return scenario.with_({"simulation.t_end": scenario.fault.Tf + after_tf})


@pytest.mark.parametrize("name", SECTION_IV)
def test_measured_presets_use_no_oracle_signal(name) -> None:
    oracle, measured = heli.preset(name), heli.preset(f"{name}_measured")
    assert oracle.signals == "oracle" and oracle.oracle_signals
    assert measured.signals == "measured" and measured.oracle_signals == []
    assert measured.name == f"{name}_measured" and measured.model_dead_zone == measured.dead_zone
    ctl = heli.controller(measured)
    assert not ctl.needs_truth and ctl.oracle_signals == []
    u = ctl.step(0.0, (0.0, 0.0))  # no truth needed
    assert all(math.isfinite(v) for v in u)


@pytest.mark.parametrize("path, value", [
    ("observer.e_vel", "truth"), ("observer.dead_zone_signal", "truth"),
    ("controller.z1", "truth"), ("controller.e5", "truth"),
    ("controller.network_input", "truth"),
])
def test_each_oracle_option_is_named(path, value) -> None:
    s = heli.preset("case_b_proposed_measured").with_({path: value})
    assert s.oracle_signals == [path] and s.signals == "oracle"
    assert heli.controller(s).oracle_signals == [path]


def test_options_a_run_does_not_use_are_not_oracle_signals() -> None:
    m = heli.preset("case_b_proposed_measured")
    # the regressor law replaces (33), so (33)'s e_pos is unused
    assert m.with_({"observer.e_pos": "truth"}).oracle_signals == []
    assert m.with_({"estimator.law": "paper", "observer.e_pos": "truth"}).oracle_signals == [
        "observer.e_pos"]
    # the comparison controller has no network input X
    assert m.with_({"controller.kind": "comparison",
                    "controller.network_input": "truth"}).oracle_signals == []


#: The signal choices of the measured form, as docs/measured-signals.md §5 lists them.
MEASURED_OPTIONS = {
    "estimator.law": "regressor",
    "observer.e_pos": "innovation",
    "observer.e_vel": "innovation",
    "observer.dead_zone_signal": "nominal",
    "controller.z1": "hhat_yf",
    "controller.e5": "zero",
    "controller.network_input": "estimate",
}


def test_measured_transform_sets_every_option() -> None:
    m = heli.measured(heli.preset("case_b_proposed"), omega_o=20.0)
    d = m.to_dict()
    for path, value in MEASURED_OPTIONS.items():
        section, key = path.split(".")
        assert d[section][key] == value, path
    assert (m.observer.P11, m.observer.P21) == (40.0, 400.0)
    kept = heli.measured(heli.preset("case_b_proposed"), omega_o=None)
    assert (kept.observer.P11, kept.observer.P21) == (500.0, 1.0)
    with pytest.raises(ConfigError) as info:
        heli.measured(heli.preset("case_b_proposed"), omega_o=-1.0)
    assert info.value.field == "omega_o"


@pytest.mark.parametrize("name", ["case_b_proposed_measured", "case_b_comparison_measured",
                                  "case_3_2_measured"])
def test_lambda_hat_converges_in_measured_form(name) -> None:
    s = short(heli.preset(name))
    r = heli.simulate(s)
    lam = s.fault.lam[0]
    assert r.status == "ok"
    before = r.t <= s.fault.Tf
    assert np.abs(r.lambda_hat[before] - 1.0).max() < 0.01  # healthy: pinned at lam_max
    settle = r.metrics["lambda_settle_time"]
    assert settle is not None and settle < 2.0, settle
    assert abs(r.lambda_hat[-1] - lam) < FINAL_BAND * lam
    assert np.all((r.lambda_hat >= s.estimator.lam_min) & (r.lambda_hat <= s.estimator.lam_max))


@pytest.mark.parametrize("lam", [0.3, 0.9])
def test_lambda_hat_converges_across_fault_sizes(lam) -> None:
    s = short(heli.preset("case_b_proposed_measured").with_({"fault.lam": lam}))
    r = heli.simulate(s)
    assert r.metrics["lambda_settle_time"] is not None
    assert abs(r.lambda_hat[-1] - lam) < FINAL_BAND * lam


def test_regressor_estimator_fails_with_a_wrong_input_gain() -> None:
    """The identifiability limit (docs/measured-signals.md §2.2): with the
    actuator 10 % weaker than the model, y_f and u fit lam * b, not lam."""
    s = short(heli.preset("case_b_proposed_measured"))
    p = s.plant
    weak = s.with_({f"plant.{k}": 0.9 * getattr(p, k) for k in ("Kpp", "Kpy", "Kyp", "Kyy")})
    r = heli.simulate(weak)
    assert r.metrics["lambda_settle_time"] is None
    assert abs(r.lambda_hat[-1] - 0.6) > 0.02 * 0.6  # outside the settle band
    # and it is biased before the fault too, where lambda = 1
    assert r.lambda_hat[r.t <= s.fault.Tf][-1] < 0.95


def test_rate_limit_bounds_lambda_hat_speed() -> None:
    s = short(heli.preset("case_b_proposed_measured"), 2.0).with_({"simulation.record_dt": 1e-4})
    r = heli.simulate(s)
    rate = np.abs(np.diff(r.lambda_hat)) / np.diff(r.t)
    # the projection's anti-windup can add to it only at the bounds
    inside = (r.lambda_hat[1:] < 0.99) & (r.lambda_hat[1:] > 0.21)
    assert rate[inside].max() <= s.estimator.rate_limit * (1 + 1e-6)
    free = heli.simulate(s.with_({"estimator.rate_limit": 0.0}))
    assert (np.abs(np.diff(free.lambda_hat)) / np.diff(free.t)).max() > 10 * s.estimator.rate_limit


def test_sampled_mode_measured_matches_continuous() -> None:
    s = short(heli.preset("case_b_proposed_measured"))
    c = heli.simulate(s)
    d = heli.simulate(s.with_({"simulation.mode": "sampled", "simulation.sample_rate": 1000.0}))
    assert d.metrics["lambda_settle_time"] is not None
    assert abs(d.lambda_hat[-1] - c.lambda_hat[-1]) < 0.005


# -- the sensor model ---------------------------------------------------------

def _healthy(**sensor) -> heli.Scenario:
    return heli.preset("case_b_proposed").with_({
        "fault.Tf": 1.0, "simulation.t_end": 0.5, "simulation.record_dt": 1e-4,
        **{f"sensor.{k}": v for k, v in sensor.items()}})


def test_sensor_noise_is_white_gaussian_with_the_given_sigma() -> None:
    sigma = (2e-3, 5e-4)
    r = heli.simulate(_healthy(noise=sigma, seed=3))
    n = r.y_f - r.x[:, :2]
    for j in range(2):
        assert abs(n[:, j].std() / sigma[j] - 1) < 0.05
        assert abs(n[:, j].mean()) < 4 * sigma[j] / math.sqrt(len(n))
        lag1 = np.corrcoef(n[1:, j], n[:-1, j])[0, 1]
        assert abs(lag1) < 4 / math.sqrt(len(n))  # one draw per step
    assert abs(np.corrcoef(n[:, 0], n[:, 1])[0, 1]) < 4 / math.sqrt(len(n))


def test_sensor_noise_is_reproducible_from_its_seed() -> None:
    a = heli.simulate(_healthy(noise=1e-3, seed=5)).y_f
    b = heli.simulate(_healthy(noise=1e-3, seed=5)).y_f
    c = heli.simulate(_healthy(noise=1e-3, seed=6)).y_f
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_sensor_resolution_rounds_the_reading() -> None:
    q = (2 * math.pi / 2880, 2 * math.pi / 4096)
    r = heli.simulate(_healthy(resolution=q))
    counts = r.y_f / np.array(q)
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
    assert np.abs(r.y_f - r.x[:, :2]).max() <= 0.5 * max(q) * (1 + 1e-12)


@pytest.mark.parametrize("path, value, field", [
    ("estimator.lam_min", 1.0, "estimator.lam_min"),
    ("estimator.gamma", 0.0, "estimator.gamma"),
    ("estimator.rate_limit", -1.0, "estimator.rate_limit"),
    ("sensor.noise", -1e-3, "sensor.noise[0]"),
    ("sensor.resolution", (0.0, -1.0), "sensor.resolution[1]"),
    ("model_dead_zone.br", 0.0, "model_dead_zone.br[0]"),
    ("observer.h0", 10.0, "observer.h0"),
    ("estimator.omega_f", 2e4, "estimator.omega_f"),
    ("estimator.antiwindup_tau", 5e-5, "estimator.antiwindup_tau"),
])
def test_bad_measured_settings_name_the_field(path, value, field) -> None:
    with pytest.raises(ConfigError) as info:
        heli.preset("case_b_proposed_measured").with_({path: value})
    assert info.value.field == field and field in str(info.value)


def test_unknown_options_are_refused() -> None:
    with pytest.raises(ConfigError, match="estimator.law"):
        heli.preset("case_b_proposed").with_({"estimator.law": "oracle"})
    with pytest.raises(ConfigError, match="controller.e5"):
        heli.preset("case_b_proposed").with_({"controller.e5": "innovation"})


# -- the real-time loop --------------------------------------------------------

#: Section V settings in measured form with the model matched to the virtual
#: plant (with the paper's model on the Aero 2 plant the estimate is biased,
#: as the report shows), fault at 1 s.
REALTIME = heli.preset("exp_b_proposed_measured").with_({
    "model": heli.PlantParams.aero2(), "fault.Tf": 1.0})


def test_virtual_aero2_runs_the_measured_form_without_truth(tmp_path) -> None:
    """The loop needs no truth, estimates lambda and stops safely. The band is
    25 %, not the simulation's 2 %: how far the wall-clock loop's stalls
    (crossed on an interpolated reading under the held command) move
    lambda_hat depends on the machine's load, so the test only catches an
    estimator that is stuck or at a bound (docs/measured-signals.md §6)."""
    b = VirtualAero2(REALTIME, rate_noise=0.01, seed=2)
    safety = SafetyLimits.for_scenario(REALTIME, watchdog_s=1.0, overrun_budget=None)
    report = run(REALTIME, b, 4.0, 500.0, tmp_path / "run.helilog", safety=safety)
    r = load_log(tmp_path / "run.helilog")
    assert report.reason == "completed" and r.intact
    assert not r.meta["truth"]["needed"] and r.meta["truth"]["options"] == []
    est = REALTIME.estimator
    assert np.all((r.lambda_hat >= est.lam_min) & (r.lambda_hat <= est.lam_max))
    late = r.t > 3.0
    print(f"\nlambda_hat over the last second: {r.lambda_hat[late].min():.3f}.."
          f"{r.lambda_hat[late].max():.3f} (lambda = {REALTIME.fault.lam[0]}); "
          f"missed periods {report.timing['missed_periods']}")
    lam = REALTIME.fault.lam[0]
    assert abs(r.lambda_hat[late].mean() - lam) < 0.25 * lam
    assert np.abs(r.u_applied).max() <= 24.0
    assert b.last_write == (0.0, 0.0) and b.last_enable is False


def test_a_held_step_returns_the_held_command_and_advances_under_it() -> None:
    s = heli.preset("case_b_proposed_measured")
    a, b = heli.controller(s), heli.controller(s)
    for ctl in (a, b):
        ctl.step(0.0, (0.01, 0.02))
    assert a.step(1e-3, (0.011, 0.021), hold=(3.0, -2.0)) == (3.0, -2.0)
    b.step(1e-3, (0.011, 0.021))
    ua, ub = a.step(2e-3, (0.012, 0.022)), b.step(2e-3, (0.012, 0.022))
    assert ua != ub  # the observer advanced under a different input
    with pytest.raises(heli.HeliError, match="hold"):
        a.step(3e-3, (0.0, 0.0), hold=(math.nan, 0.0))


def test_a_start_away_from_zero_is_at_rest_for_the_estimator() -> None:
    """The filters start at rest at the first measurement, F phi included
    (model.md), so a start at theta = 0.3 rad with a pitch stiffness in the
    model does not move lambda_hat before the fault."""
    s = heli.preset("exp_b_proposed_measured").with_({
        "model": heli.PlantParams.aero2(), "simulation.x0": (0.3, 0.0, 0.0, 0.0),
        "simulation.t_end": 1.0})
    r = heli.simulate(s)
    assert r.lambda_hat.min() > 0.99, r.lambda_hat.min()


def test_sampled_filters_need_a_short_enough_period() -> None:
    with pytest.raises(ConfigError) as info:
        heli.preset("case_b_proposed_measured").with_({
            "simulation.mode": "sampled", "simulation.sample_rate": 50.0,
            "simulation.record_dt": 0.02, "estimator.omega_f": 60.0})
    assert info.value.field == "estimator.omega_f" and "1 / step" in str(info.value)


def test_the_loop_refuses_a_filter_too_fast_for_its_rate(tmp_path) -> None:
    s = REALTIME.with_({"estimator.omega_f": 600.0})  # fine at dt = 1e-4
    b = VirtualAero2(s)
    with pytest.raises(ConfigError) as info:
        run(s, b, 0.1, 500.0, tmp_path / "x.helilog")
    assert info.value.field == "estimator.omega_f"
    assert not b.events  # refused before the machine was opened
