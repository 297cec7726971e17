"""Robustness (issue 29): a public function takes any array-like of the
right shape and refuses everything else with a TypeError or a heli error
saying what was expected; never a panic, a NaN, a silent clamp or a
KeyError from deep inside. Here: the sweep's arguments and executors, the
tables of a run that diverged at once, and the seeds of the rehearsal."""

from __future__ import annotations

import warnings
from concurrent.futures import Executor, Future, ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import heli
from heli.errors import ConfigError, HeliError
from heli.sweep import sweep

TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}
#: Diverged at t = 0: the initial state is already past the limit.
AT_ONCE = {"simulation.x0": [10.0, 0.0, 0.0, 0.0], "simulation.divergence_limit": 5.0}


@pytest.fixture(scope="module")
def base() -> heli.Scenario:
    return heli.preset("case_1_1").with_(TINY)


class Returning(Executor):
    """An executor whose every future returns ``value``, whatever it was asked."""

    def __init__(self, value: object) -> None:
        self.value = value

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        future.set_result(self.value)
        return future


GOOD = {"status": "ok", "field": "", "message": "", "metrics": {}, "trajectory": None}
GARBAGE = [None, "x", 3, [], [None], [1], [{}], [{"status": "ok"}], ({**GOOD},),
           [{**GOOD, "metrics": None}], [{**GOOD, "field": 1}], [{**GOOD, "metrics": {"rms": "x"}}],
           [{**GOOD, "metrics": {"tracking_rms_pre_0": "x"}}], [{**GOOD, "status": "fine"}],
           [{**GOOD, "trajectory": {"t": []}}], [GOOD, GOOD]]


@pytest.mark.parametrize("garbage", GARBAGE, ids=repr)
def test_an_executor_returning_garbage_is_a_heli_error(base, garbage) -> None:
    with pytest.raises(HeliError, match="Returning returned, for runs 0..0, what is not their outcomes"):
        sweep(base, {"observer.r1": [0.5]}, executor=Returning(garbage))


def test_an_executor_returning_the_wrong_trajectories_is_a_heli_error(base) -> None:
    with ThreadPoolExecutor(1) as pool:
        good = sweep(base, {"observer.r1": [0.5]}, executor=pool)
    assert good["status"].tolist() == ["ok"]
    with pytest.raises(HeliError, match="lacks its trajectory"):
        sweep(base, {"observer.r1": [0.5]}, executor=Returning([GOOD]), keep="trajectories")


def test_a_real_executor_passes_the_check(base) -> None:
    with ThreadPoolExecutor(2) as pool:
        frame = sweep(base, {"observer.r1": [0.5, -1.0]}, executor=pool)
        data = sweep(base.with_(AT_ONCE), {"observer.r1": [0.5]}, executor=pool, keep="trajectories")
    assert frame["status"].tolist() == ["ok", "invalid"]
    assert data.sizes["time"] == 0


def test_resume_without_a_checkpoint_is_a_config_error(base) -> None:
    with pytest.raises(ConfigError, match="resume=True needs checkpoint=DIR") as e:
        sweep(base, {"observer.r1": [0.5]}, resume=True)
    assert e.value.field == "resume"


@pytest.mark.parametrize("name,value", [("resume", "yes"), ("resume", 1), ("progress", "no"),
                                        ("progress", 0), ("seed", -1), ("seed", True), ("seed", 1.5)])
def test_flags_and_seeds_of_the_wrong_kind_are_config_errors(base, name, value) -> None:
    with pytest.raises(ConfigError, match=f"{name} must be") as e:
        sweep(base, {"observer.r1": [0.5]}, **{name: value})
    assert e.value.field == name


def test_a_numpy_seed_is_an_int(base) -> None:
    frame = sweep(base, {"observer.r1": [0.5]}, seed=np.int64(3))
    assert frame["status"].tolist() == ["ok"]


def test_the_tables_of_a_run_diverged_at_once(base) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = heli.simulate(base.with_(AT_ONCE))
    assert result.diverged and len(result.t) == 0
    frame = result.to_pandas()
    assert len(frame) == 0 and list(frame.columns) == ["time", "signal", "channel", "value", "unit"]
    assert result.to_xarray().sizes["time"] == 0


@settings(max_examples=25, deadline=None)
@given(st.one_of(st.integers(max_value=-1), st.booleans(), st.floats(), st.text(max_size=3)))
def test_the_virtual_aero2_and_simulated_clock_refuse_bad_seeds(base, seed) -> None:
    from heli.hardware.virtual import VirtualAero2
    from heli.realtime.simclock import SimulatedClock

    with pytest.raises(ConfigError, match="seed must be an integer >= 0"):
        VirtualAero2(base, seed=seed)
    with pytest.raises(ConfigError, match="seed must be an integer >= 0"):
        SimulatedClock(seed=seed)
