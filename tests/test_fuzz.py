"""Fuzzing the configuration: random overrides of presets and random TOML
files. Every outcome must be a HeliError that names a field or the file, a
run reported as diverged (with its reason), or an ok run with finite metrics;
never another exception, a panic or a hang. Seeded (derandomised), a few
hundred examples in well under a minute."""

from __future__ import annotations

import math

import pytest
import tomli_w
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import heli
from heli.errors import ConfigError, HeliError
from scenario_paths import get, leaves, near

#: Presets the overrides start from: both controllers, no compensation, 55
#: nodes sampled... and the measured form.
PRESETS = ("case_b_proposed", "case_b_comparison", "case_c_no_compensation", "exp_b_proposed",
           "case_b_proposed_measured")
#: Every base is short, with a step budget a few hundred ms of work can meet:
#: an override that asks for more steps must be refused, not run.
SHORT = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.max_steps": 20_000}
#: Per example, ms: a hang fails the example.
DEADLINE_MS = 10_000
EXAMPLES = 300


#: Every key of a scenario but the budget itself (which the fuzz relies on).
KEYS = sorted(set(leaves(heli.preset("case_b_proposed").to_dict())) - {"simulation.max_steps"})
_WORDS = ("truth", "zero", "innovation", "estimate", "grid", "diagonal", "explicit", "sampled",
          "continuous", "printed", "corrected", "lyapunov", "consistent", "observer", "regressor",
          "paper", "nominal", "command", "filter", "analytic", "proposed", "comparison", "", "../x")
_NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-10.0, max_value=10.0),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([0, 1, -1, 1e-12, 1e12, 10**400, 55, 256, 4]),
)
VALUES = st.one_of(
    _NUMBERS, st.booleans(), st.sampled_from(_WORDS), st.text(max_size=6),
    st.lists(_NUMBERS, max_size=9), st.lists(st.lists(_NUMBERS, max_size=3), max_size=3),
    st.dictionaries(st.sampled_from(["a", "enabled", "pitch"]), _NUMBERS, max_size=2),
)


def _check_run(scenario: heli.Scenario) -> None:
    r = heli.simulate(scenario)
    event(r.status)
    if r.status == "diverged":
        assert r.metrics["diverged_reason"], r.metrics
        assert r.divergence.startswith("diverged at t = ")
        return
    assert r.status == "ok"
    for name in heli.run.result.METRIC_NAMES:
        value = r.metrics[name]
        values = value if isinstance(value, list) else [value]
        # None only where a metric has no samples (e.g. no fault within the run)
        assert all(v is None or math.isfinite(v) for v in values), (name, value)


@settings(max_examples=EXAMPLES, deadline=DEADLINE_MS, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(preset=st.sampled_from(PRESETS), data=st.data())
def test_random_overrides_give_a_clean_error_or_a_sane_run(preset, data) -> None:
    # Over 10 s: EXAMPLES seeded draws, each validated and most run (SHORT
    # keeps each run to 0.05 s); fewer would search less of the configuration.
    base = heli.preset(preset).with_(SHORT)
    plain = base.to_dict()
    keys = data.draw(st.lists(st.sampled_from(KEYS), min_size=1, max_size=3, unique=True))
    overrides = {}
    for key in keys:
        # half the time a value near the current one (a run, often), else anything
        if data.draw(st.booleans()):
            overrides[key] = near(get(plain, key), data.draw(st.sampled_from([0.0, 0.1, 0.5, 2.0, 10.0, -1.0])))
        else:
            overrides[key] = data.draw(VALUES)
    try:
        scenario = base.with_(overrides)
    except ConfigError as e:
        event("refused")
        assert e.field and e.field in str(e) or e.field in overrides, (e.field, str(e))
        return
    _check_run(scenario)


_TOML = st.one_of(
    # a scenario table with random sections and keys
    st.dictionaries(st.sampled_from(["simulation", "fault", "observer", "rbf", "controller", "x"]),
                    st.dictionaries(st.sampled_from(["t_end", "Tf", "P11", "nodes", "kind", "dt", "lam",
                                                     "max_steps", "typo"]),
                                    st.one_of(st.floats(allow_nan=False), st.integers(-5, 10**6),
                                              st.sampled_from(_WORDS), st.booleans()),
                                    max_size=3),
                    max_size=3).map(tomli_w.dumps),
    # arbitrary text, and TOML-ish lines
    st.text(max_size=60),
    st.lists(st.sampled_from(["[simulation]", "t_end = ", "= 3", "[[rbf]]", "dt = 1e-4", "x = [1,",
                              "name = \"../../etc\"", "\x00", "Tf = inf"]), max_size=6).map("\n".join),
)


@settings(max_examples=EXAMPLES, deadline=DEADLINE_MS, derandomize=True, database=None)
@given(text=_TOML)
def test_random_toml_files_load_or_fail_cleanly(tmp_path_factory, text) -> None:
    path = tmp_path_factory.mktemp("toml") / "s.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        heli.load_scenario(path)
        event("loaded")
    except HeliError as e:
        event(type(e).__name__)
        assert str(path.name) in str(e) or getattr(e, "field", ""), str(e)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1.0, 10**400, "1", [1.0, 2.0]])
def test_a_bad_number_names_its_field(value) -> None:
    with pytest.raises(ConfigError) as e:
        heli.preset("case_b_proposed").with_({"simulation.dt": value})
    assert e.value.field.startswith("simulation.dt")
