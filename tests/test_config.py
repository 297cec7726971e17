"""Scenario schema (docs/scenario.md): conversion, TOML round trip, errors, presets."""

import dataclasses
import json

import pytest

from heli.config import Fault, PlantParams, Scenario, load_scenario
from heli.errors import ConfigError, HeliError
from heli.config.presets import preset, presets

NAMES = [
    "case_1_1", "case_1_2", "case_1_3", "case_2_1", "case_2_2", "case_2_3",
    "case_3_1", "case_3_2", "case_b_proposed", "case_b_comparison",
    "case_c_proposed", "case_c_no_compensation",
    "case_4_1", "case_4_2", "case_4_3", "case_5_1", "case_5_2", "case_5_3",
    "case_6_1", "case_6_2", "exp_b_proposed", "exp_b_comparison",
    "exp_c_proposed", "exp_c_no_compensation",
    "exp_b_proposed_twin", "exp_b_comparison_twin", "exp_c_proposed_twin",
    "exp_c_no_compensation_twin",
    "case_b_lqr", "case_b_pid", "case_c_lqr", "case_c_pid", "exp_b_lqr", "exp_b_pid",
    "exp_c_lqr", "exp_c_pid",
    "exp_b_proposed_wind", "exp_b_comparison_wind", "exp_c_proposed_wind",
    "exp_c_no_compensation_wind", "exp_b_lqr_wind", "exp_b_pid_wind", "exp_c_lqr_wind", "exp_c_pid_wind",
]
#: The identification experiments (docs/identification.md): no measured form
#: (they read no signal at all).
EXPERIMENTS = ["ident_step_rotor0", "ident_step_rotor1", "ident_free_decay", "ident_prbs_rotor0",
               "ident_chirp_rotor0"]
# The lag-aware controllers (docs/ftc-machine.md): measured signals only, no measured form.
MACHINE = ["exp_b_ftc_twin", "exp_b_ftlqr_twin", "exp_b_ftc_identified", "exp_b_ftlqr_identified"]

# The string options and their allowed values, as docs/scenario.md lists them.
ENUMS = {
    "observer.h_law": ["corrected", "printed"],
    "observer.e_pos": ["truth", "innovation"],
    "observer.e_vel": ["truth", "zero"],
    "observer.dead_zone_signal": ["truth", "command"],
    "controller.kind": ["proposed", "comparison", "no_fault_compensation", "lqr", "pid", "excitation", "ftc",
                        "ftlqr"],
    "baseline.rate": ["dirty_derivative", "observer"],
    "baseline.feedforward": ["model", "hover", "none"],
    "controller.c2_sign": ["lyapunov", "printed"],
    "controller.alpha1_dot": ["analytic", "filter"],
    "controller.z1": ["hhat_yf", "truth"],
    "controller.e5": ["truth", "zero"],
    "controller.network_input": ["truth", "estimate"],
    "rbf.exp": ["fast", "libm"],
    "rbf.observer.layout": ["grid", "diagonal", "explicit"],
    "rbf.controller.layout": ["grid", "diagonal", "explicit"],
    "simulation.mode": ["continuous", "sampled"],
    "plant.rotor.model": ["off", "lag", "motor"],
    "disturbance.kind": ["none", "gusts"],
}


def nested(path, value):
    """{"a": {"b": value}} from "a.b"."""
    *parents, leaf = path.split(".")
    data = {leaf: value}
    for key in reversed(parents):
        data = {key: data}
    return data


def section_of(path):
    """The section class holding the leaf of ``path``, and the leaf's name."""
    *parents, leaf = path.split(".")
    obj = Scenario()
    for key in parents:
        obj = getattr(obj, key)
    return type(obj), leaf


def raises_config(path, value, fn, *args):
    """ConfigError from fn(*args), naming ``path`` and carrying ``value``."""
    with pytest.raises(ConfigError) as info:
        fn(*args)
    err = info.value
    assert err.field == path and err.value == value and path in str(err)
    return err


def test_presets_lists_all_names():
    assert presets() == NAMES + EXPERIMENTS + MACHINE + [f"{n}_measured" for n in NAMES]


@pytest.mark.parametrize("name", NAMES)
def test_preset_toml_round_trip(name, tmp_path):
    s = preset(name)
    assert s.name == name and "Fig." in s.description
    path = tmp_path / f"{name}.toml"
    s.save(path)
    loaded = load_scenario(path)
    assert loaded == s
    assert loaded.to_dict() == s.to_dict()
    assert Scenario.from_dict(json.loads(json.dumps(s.to_dict()))) == s


def test_round_trip_exact_floats_and_centres(tmp_path):
    s = Scenario().with_({
        "observer.r2": 1 / 3, "simulation.dt": 1e-5, "controller.c1": [0.1, 2e-7],
        "rbf.nodes": 55, "rbf.controller.layout": "diagonal", "rbf.observer.layout": "explicit",
        "rbf.observer.centres": [[i / 7, -i / 9, 0.1, 1e-9] for i in range(55)],
    })
    s.save(tmp_path / "s.toml")
    assert load_scenario(tmp_path / "s.toml") == s


def test_defaults_and_to_dict_keys():
    s = Scenario.from_dict({})
    assert s == Scenario()
    assert s.model == PlantParams.paper() == PlantParams()
    d = s.to_dict()
    assert list(d) == ["name", "description", "plant", "model", "dead_zone", "model_dead_zone",
                       "saturation", "fault", "rbf", "observer", "controller", "estimator",
                       "baseline", "excitation", "ftc", "ftlqr", "sensor", "disturbance", "reference",
                       "simulation"]
    assert d["rbf"]["observer"]["centres"] == [] and d["fault"]["lam"] == [0.6, 0.6]
    assert d["simulation"]["dt"] == 1e-4 and d["controller"]["alpha1_iterations"] == 3
    json.dumps(d)


def test_unknown_keys():
    raises_config("foo", 1, Scenario.from_dict, {"foo": 1})
    err = raises_config("observer.foo", 2, Scenario.from_dict, {"observer": {"foo": 2}})
    assert str(err) == "unknown key 'observer.foo'"
    raises_config("rbf.observer.bar", 3, Scenario.from_dict, nested("rbf.observer.bar", 3))


@pytest.mark.parametrize("path, value", [
    ("observer.P11", "500"),           # string for a float
    ("observer.P11", True),            # bool for a float
    ("dead_zone.enabled", 1),          # int for a bool
    ("rbf.nodes", 256.0),              # float for an int
    ("name", 3),
    ("simulation.x0", [0.0, 0.0]),     # wrong length
    ("fault.lam", [0.6, 0.6, 0.6]),    # wrong length, 2-vector
    ("controller.c1", ["a", 1.0]),     # wrong element type
    ("rbf.observer.centres", [[0.0, "x"]]),
    ("observer", 5),                   # scalar for a section
])
def test_wrong_types(path, value):
    err = raises_config(path, value, Scenario.from_dict, nested(path, value))
    assert str(err).startswith(f"{path} must be ") and str(err).endswith(f", got {value!r}")


@pytest.mark.parametrize("path", ENUMS)
def test_enum_values(path):
    cls, leaf = section_of(path)
    for ok in ENUMS[path]:  # accepted (checked on the section: no range rules)
        assert getattr(cls.from_dict({leaf: ok}), leaf) == ok
    err = raises_config(path, "bogus", Scenario.from_dict, nested(path, "bogus"))
    assert all(repr(v) in str(err) for v in ENUMS[path])


def test_ints_converted_and_scalars_broadcast():
    s = Scenario.from_dict({"fault": {"lam": 1, "Tf": 15}, "controller": {"c1": 18}})
    assert s.fault == Fault(lam=(1.0, 1.0), Tf=15.0)
    assert all(type(v) is float for v in (*s.fault.lam, s.fault.Tf, *s.controller.c1))
    assert Scenario().with_({"fault.lam": 0.7}).fault.lam == (0.7, 0.7)
    assert Fault(lam=0.5).lam == (0.5, 0.5)


def test_with_returns_new_scenario():
    base = preset("case_b_proposed")
    before = base.to_dict()
    new = base.with_({"fault.lam": 0.7, "controller.c1": [18, 19], "rbf.observer.width": 2})
    assert new is not base and new != base
    assert base.to_dict() == before
    assert new.fault.lam == (0.7, 0.7) and new.controller.c1 == (18.0, 19.0)
    assert new.rbf.observer.width == 2.0 and new.rbf.controller.width == 0.7
    assert new.with_({"plant": PlantParams.aero2()}).plant == PlantParams.aero2()
    with pytest.raises(dataclasses.FrozenInstanceError):
        new.name = "x"


@pytest.mark.parametrize("path", ["fault.foo", "nosuch", "nosuch.x", "fault.lam.x",
                                  "rbf.observer.foo"])
def test_with_unknown_path(path):
    err = raises_config(path, 1, Scenario().with_, {path: 1})
    assert str(err) == f"unknown key '{path}'"


def test_unknown_preset():
    with pytest.raises(ConfigError) as info:
        preset("nope")
    assert "unknown preset 'nope'" in str(info.value)
    assert f"heli.presets() (or `heli scenarios`) lists the {len(presets())}" in str(info.value)
    with pytest.raises(ConfigError, match="did you mean 'case_b_proposed'"):
        preset("case_b_propsed")


def test_errors_hierarchy():
    err = ConfigError("observer.P11", -5, "observer.P11 must be > 0, got -5")
    assert isinstance(err, HeliError) and isinstance(err, ValueError)
    assert str(err) == "observer.P11 must be > 0, got -5"


def test_sections_alone_are_not_range_checked():
    assert PlantParams(m=-1.0).m == -1.0


# Range rules are the Rust core's (heli._core.validate_scenario).
def test_range_error_observer_gain():
    with pytest.raises(ConfigError) as info:
        Scenario().with_({"observer.P11": -5})
    assert str(info.value) == "observer.P11 must be > 0, got -5"
    assert info.value.field == "observer.P11"


def test_range_error_plant_mass():
    with pytest.raises(ConfigError) as info:
        Scenario(plant=PlantParams(m=0.0))
    assert info.value.field == "plant.m"
    assert str(info.value).startswith("plant.m must be > 0")


def test_preset_values():
    b = preset("case_b_comparison")
    assert b.controller.kind == "comparison" and b.plant == b.model == PlantParams.paper()
    assert preset("case_1_1").observer.r2 == 0.001 and preset("case_2_3").observer.r1 == 1.8
    assert preset("case_3_2").fault.Tf == 15.0
    assert preset("case_c_no_compensation").controller.kind == "no_fault_compensation"
    v = preset("case_4_2")
    assert (v.observer.r1, v.observer.r2) == (0.15, 1e-4) and "rratum" in v.description
    assert v.plant == PlantParams.aero2() and v.model == PlantParams.paper()
    assert v.rbf.nodes == 55 and v.rbf.observer.layout == v.rbf.controller.layout == "diagonal"
    assert v.saturation.enabled and v.saturation.limit == (24.0, 24.0)
    assert v.fault.lam == (0.7, 0.7) and v.controller.c2 == (19.0, 19.0)
    assert preset("case_5_3").observer.r2 == 1e-4
    assert preset("exp_c_no_compensation").controller.kind == "no_fault_compensation"


def test_non_finite_numbers_are_named_errors():
    for value in (float("nan"), [1.0, float("inf")]):
        with pytest.raises(ConfigError, match=r"^fault\.lam must be finite, got (nan|inf)$"):
            preset("case_b_proposed").with_({"fault.lam": value})
