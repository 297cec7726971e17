"""A setting that the chosen mode ignores warns (issue 28, item 4): every key
of the core's one rule (``heli_core::scenario::inactive``), set away from its
default, gives a SuspiciousSettingWarning naming the key and the mode that
ignores it, and none once the mode uses it. The table below covers every key
the core lists (checked), each with the mode that ignores it and one that
uses it. (A setting no mode could use is refused outright instead, such as
``simulation.integrator = "dp5"`` in sampled mode: a ConfigError.)"""

from __future__ import annotations

import warnings

import pytest

import heli
from heli import SuspiciousSettingWarning, _core
from heli.run.diagnostics import inactive_settings

MOTOR = {"plant.rotor.model": "motor"}
QUADRATIC = {**MOTOR, "plant.rotor.propeller": "quadratic"}
STOPS = {"plant.stops.enabled": True}
DP5 = {"simulation.integrator": "dp5"}
GUSTS = {"disturbance.kind": "gusts"}
#: key -> (a value away from the default, the mode that ignores it, the mode that uses it)
CASES = {
    "plant.rotor.tau": (0.05, {}, {"plant.rotor.model": "lag"}),
    **{f"plant.rotor.{k}": (v, {}, MOTOR) for k, v in (
        ("Rm", 9.0), ("kt", 0.04), ("km", 0.04), ("Lm", 1e-4), ("Jm", 5e-6), ("J_prop", 4e-5),
        ("amp_tau", 0.01), ("i_peak", 1.5), ("slew", 300.0))},
    "plant.rotor.propeller": ("quadratic", {}, MOTOR),
    "plant.rotor.b": (4e-5, QUADRATIC, MOTOR),
    "plant.rotor.c2": (2e-7, MOTOR, QUADRATIC),
    "plant.rotor.thrust_gain": (3e-4, MOTOR, QUADRATIC),
    **{f"plant.stops.{k}": (v, {}, STOPS) for k, v in (("lower", -0.8), ("upper", 0.8), ("stiffness", 500.0),
                                                        ("damping", 5.0))},
    "plant.pivot.theta0": (0.1, {}, {"plant.pivot.KG": 0.02}),
    "rbf.exp": ("libm", {"rbf.observer.layout": "grid"}, {"rbf.observer.layout": "diagonal"}),
    "saturation.limit": (20.0, {}, {"saturation.enabled": True}),
    **{f"dead_zone.{k}": (v, {"dead_zone.enabled": False}, {}) for k, v in (
        ("br", 1.4), ("bl", 1.4), ("hr", 0.4), ("hl", -0.3))},
    "simulation.sample_rate": (500.0, {"simulation.record_dt": 2e-3},
                               {"simulation.mode": "sampled", "simulation.record_dt": 2e-3}),
    "simulation.rtol": (1e-7, {}, DP5),
    "simulation.atol": (1e-10, {}, DP5),
    "simulation.corner_events": (False, DP5, {}),
    **{f"disturbance.{k}": (v, {}, GUSTS) for k, v in (
        ("amplitude", 0.02), ("bandwidth", 2.0), ("mean", 0.001), ("seed", 3), ("sample_dt", 0.02))},
    "sensor.seed": (5, {}, {"sensor.noise": 1e-4}),
    **{f"controller.{k}": (v, {}, {"controller.kind": "comparison"}) for k, v in (
        ("d1", 0.3), ("lambda5", 2.0), ("sigma5", 0.02), ("omega0", 0.1))},
    "baseline.lqr_k": (((1.0, 0.0, 0.0, 0.0, 1.0, 0.0), (0.0, 1.0, 0.0, 0.0, 0.0, 1.0)), {},
                       {"controller.kind": "lqr"}),
    **{f"baseline.{k}": (v, {}, {"controller.kind": "pid"}) for k, v in (
        ("kp", 100.0), ("ki", 10.0), ("kd", 5.0), ("decoupler", False))},
    **{f"baseline.{k}": (v, {}, {"controller.kind": "pid"}) for k, v in (
        ("rate", "observer"), ("rate_tau", 0.02), ("feedforward", "hover"), ("antiwindup", 5.0))},
    **{f"excitation.{k}": (v, {}, {"controller.kind": "excitation"}) for k, v in (
        ("signal", "prbs"), ("amplitude", 4.0), ("offset", 1.0), ("start", 0.5), ("f0", 0.1), ("f1", 2.0),
        ("sweep", 30.0), ("hold", 1.0), ("seed", 2))},
}


def test_the_table_covers_every_key_of_the_core_s_rule() -> None:
    assert sorted(CASES) == sorted(_core.inactive_keys())


@pytest.mark.parametrize("key", sorted(CASES))
def test_an_ignored_setting_is_named_with_its_mode(key) -> None:
    value, ignoring, using = CASES[key]
    base = heli.Scenario()
    ignored = base.with_({**ignoring, key: value})
    found = dict(inactive_settings(ignored))
    assert key in found, f"{key} = {value!r} under {ignoring} was not found inactive"
    mode_key = found[key].split(" = ")[0]
    assert mode_key in {*ignoring, *using}, found[key]
    used = base.with_({**using, key: value})
    assert key not in dict(inactive_settings(used)), f"{key} under {using} found inactive"


def test_simulate_warns_once_naming_the_key_and_the_mode() -> None:
    s = heli.preset("case_b_proposed").with_({"plant.rotor.tau": 0.05, "simulation.t_end": 0.05, "fault.Tf": 0.02})
    with pytest.warns(SuspiciousSettingWarning,
                      match=r'set but inactive: plant.rotor.tau \(ignored with plant.rotor.model = "off"\)'):
        heli.simulate(s)


def test_no_preset_sets_what_it_ignores() -> None:
    assert {n: inactive_settings(heli.preset(n)) for n in heli.presets() if inactive_settings(heli.preset(n))} == {}


def test_the_defaults_warn_of_nothing() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", SuspiciousSettingWarning)
        assert inactive_settings(heli.Scenario()) == []
