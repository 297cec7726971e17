"""The wind of Section V (docs/wind.md) from Python: the ``[disturbance]``
section's errors and defaults (the Rust core's), the same run from the batch
runner as from one simulate call, a zero wind that changes nothing, the
virtual Aero 2's wind from the core, and the audit's wind sets, claim, sweep
and figure on a tiny horizon."""

from __future__ import annotations

import json
import types

import numpy as np
import pytest

import heli
from heli import _core
from heli.config import Disturbance
from heli.errors import ConfigError
from heli.hardware import VirtualAero2
from heli.reproduce.judging.rules import VERDICTS

#: Short runs across the fault: every test here takes a fraction of a second.
T_END, TF = 0.3, 0.15

TRAJECTORY = ("t", "x", "x_hat", "x_d", "u", "u_applied", "y_f", "lambda_hat", "zeta_hat")


def short(name: str, **overrides) -> heli.Scenario:
    return heli.preset(name).with_({"simulation.t_end": T_END, "fault.Tf": TF, **overrides})


MODES = {
    "rk4": {},
    "dp5": {"simulation.integrator": "dp5"},
    "sampled": {"simulation.mode": "sampled"},
}


@pytest.mark.parametrize("path, value, says", [
    ("disturbance.amplitude", -0.01, "must be >= 0"),
    ("disturbance.bandwidth", 0.0, "must be > 0"),
    ("disturbance.sample_dt", 0.0, "must be > 0"),
    ("disturbance.sample_dt", 0.2, "ten grid steps"),          # 0.2 s x 1 Hz > 0.1
    ("disturbance.sample_dt", 0.00015, "whole multiple"),      # not on the 1e-4 s steps
])
def test_bad_values_name_the_field_and_the_value(path, value, says) -> None:
    with pytest.raises(ConfigError) as e:
        heli.preset("exp_b_proposed_wind").with_({path: value})
    assert e.value.field.startswith(path) and says in str(e.value) and f"got {value:g}" in str(e.value)


@pytest.mark.parametrize("path, value", [
    ("disturbance.kind", "fan"), ("disturbance.seed", 1.5), ("disturbance.mean", "x"),
])
def test_wrong_types_name_the_field(path, value) -> None:
    with pytest.raises(ConfigError) as e:
        heli.Scenario().with_({path: value})
    assert e.value.field == path


def test_the_grid_rule_follows_the_step_of_each_mode() -> None:
    # 5 ms: a whole multiple of dt = 1e-4 s, of record_dt = 1 ms (dp5) and of
    # the 1 ms sample period; not of the 2 ms period at 500 Hz.
    for overrides in MODES.values():
        short("exp_b_proposed_wind", **{"disturbance.sample_dt": 0.005, **overrides})
    with pytest.raises(ConfigError, match="whole multiple of the simulator's step 0.002"):
        short("exp_b_proposed_wind", **{"disturbance.sample_dt": 0.005, "simulation.mode": "sampled",
                                        "simulation.sample_rate": 500.0, "simulation.record_dt": 0.002})
    # No torque, no rule: a grid that fits no step is legal when nothing acts.
    short("exp_b_proposed", **{"disturbance.sample_dt": 0.00015})


def test_python_defaults_are_the_cores() -> None:
    # The core fills a missing section with its Default; measured_form
    # returns the whole scenario as the core serialises it.
    data = heli.Scenario().to_dict()
    del data["disturbance"]
    core = json.loads(_core.measured_form(json.dumps(data)))["disturbance"]
    assert core == Disturbance().to_dict()
    assert Disturbance().kind == "none"


def test_the_batch_runner_gives_the_single_run(tmp_path) -> None:
    for name, overrides in MODES.items():
        sc = short("exp_b_proposed_wind", **overrides)
        alone = heli.simulate(sc)
        other = short("exp_b_proposed_wind", **{"disturbance.seed": 3, **overrides})
        batch = _core.run_batch([json.dumps(s.to_dict()) for s in (sc, other, sc)], trajectories=True,
                                workers=2)
        for raw in (batch[0], batch[2]):
            for key in TRAJECTORY:
                assert np.array_equal(raw["trajectory"][key], getattr(alone, key)), (name, key)
        assert not np.array_equal(batch[1]["trajectory"]["x"], alone.x), name


def test_a_zero_wind_changes_nothing() -> None:
    for name, overrides in MODES.items():
        calm = heli.simulate(short("exp_b_proposed", **overrides))
        zero = heli.simulate(short("exp_b_proposed_wind", **{"disturbance.amplitude": 0.0, **overrides}))
        windy = heli.simulate(short("exp_b_proposed_wind", **overrides))
        for key in TRAJECTORY:
            assert np.array_equal(getattr(zero, key), getattr(calm, key)), (name, key)
        assert not np.array_equal(windy.x, calm.x), name


def test_the_wind_presets_are_the_section_v_cases_with_gusts() -> None:
    for name in ("exp_b_proposed", "exp_b_comparison", "exp_c_proposed", "exp_c_no_compensation"):
        windy, calm = heli.preset(f"{name}_wind"), heli.preset(name)
        assert windy.disturbance == Disturbance(kind="gusts")
        assert windy.with_({"disturbance": Disturbance(), "name": name,
                            "description": calm.description}) == calm
        assert heli.preset(f"{name}_wind_measured").disturbance.kind == "gusts"
    assert all(heli.preset(n).disturbance.kind == "none" for n in heli.presets() if "wind" not in n)


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def _drive(scenario: heli.Scenario, steps=((0.0137, (6.0, 4.0)), (0.05, (5.0, -3.0)), (0.0213, (7.0, 2.0)))):
    """The true state of a virtual Aero 2 after some writes at uneven times."""
    clock = FakeClock()
    v = VirtualAero2(scenario, clock=clock)
    v.open(500.0, 1.0)
    v.enable(True)
    for dt, u in steps * 4:
        v.write(*u)
        clock.now += dt
        v.read()
    return np.array(v.state)


def test_the_virtual_aero2_blows_the_cores_wind() -> None:
    calm = _drive(heli.preset("exp_b_proposed"))
    windy = _drive(heli.preset("exp_b_proposed_wind"))
    assert np.array_equal(windy, _drive(heli.preset("exp_b_proposed_wind")))  # one seed, one run
    assert not np.array_equal(windy, calm)
    assert not np.array_equal(windy, _drive(heli.preset("exp_b_proposed_wind").with_({"disturbance.seed": 1})))
    zero = heli.preset("exp_b_proposed_wind").with_({"disturbance.amplitude": 0.0})
    assert np.array_equal(_drive(zero), calm)


def test_plantsim_holds_the_torque_on_the_grid() -> None:
    # Spans that meet inside a grid interval or on a grid point give the run
    # of one span (binary fractions: exact), i.e. the wind lives on its own
    # grid, not on the caller's spans.
    sc = heli.preset("exp_b_proposed_wind").with_({"disturbance.sample_dt": 1 / 128,
                                                    "simulation.dt": 1 / 8192,
                                                    "simulation.record_dt": 1 / 128})
    text = json.dumps(sc.to_dict())
    whole, pieces = _core.PlantSim(text), _core.PlantSim(text)
    whole.advance((6.0, 3.0), 5 / 128)
    for d in (1 / 128, 1.5 / 128, 0.5 / 128, 2 / 128):
        pieces.advance((6.0, 3.0), d)
    assert whole.state == pieces.state


def test_reproduce_wind_sets_claim_sweep_and_figure(tmp_path) -> None:
    from heli.reproduce.judging.wind import WIND_CLAIM, judge_wind
    from heli.reproduce.planning.cases import EXPERIMENT_CASES
    from heli.reproduce.planning.plan import Plan, Variant, add_set
    from heli.reproduce.planning.wind import (QUICK_SWEEP_AMPLITUDES, SWEEP_CASES, SWEEP_SET, WIND_CASES,
                                              WIND_SET, sweep_label, wind_sets)
    from heli.reproduce.running.measures import measure
    from heli.reproduce.running.runner import run_all
    from heli.reproduce.running.store import Store
    from heli.reproduce.writing.wind import FIGURE, draw_wind_figure, wind_rows, wind_section

    p, keys = Plan(quick=True), {}
    add_set(p, keys, Variant("section_v", "Section V", {}, "baseline", "full", cases=EXPERIMENT_CASES),
             True)
    wind_sets(p, keys, True)
    assert all((WIND_SET, c) in p.index for c in WIND_CASES)
    assert all((SWEEP_SET, sweep_label(c, a)) in p.index for c in SWEEP_CASES for a in QUICK_SWEEP_AMPLITUDES)
    # A tiny horizon: 0.6 s, the fault at 0.2 s.
    for run in p.runs.values():
        run.scenario = run.scenario.with_({"simulation.t_end": 0.6, "fault.Tf": 0.2})
    assert p.run_of(WIND_SET, WIND_CASES[0]).scenario.disturbance.kind == "gusts"
    store = Store(p)

    def keep(run, result, seconds) -> None:
        store.metrics[run.id], store.measures[run.id] = result.metrics, measure(result)

    run_all(p.runs.values(), keep, workers=2, show_progress=False)
    found = judge_wind(store)
    f = found[WIND_CLAIM.id]
    assert f.verdict in VERDICTS and f.text == WIND_CLAIM.text
    assert len(f.rows) == len(WIND_CASES) + 1  # and the measured form
    o = types.SimpleNamespace(store=store, wind=found)
    (row,) = wind_rows(o)
    assert row[:2] == (WIND_CLAIM.text, f.verdict)
    text = "\n".join(wind_section(o))
    assert "### Wind amplitude sweep" in text and f"Verdict: **{f.verdict}**" in text
    paths = draw_wind_figure(o, tmp_path)
    assert [q.name for q in paths] == [f"{FIGURE}.png", f"{FIGURE}.svg"]
    assert all(q.stat().st_size > 10_000 for q in paths)
