"""A simulator steps one run, bounded and interruptible (robustness rules 3,
8, 9 and 11): it never runs past t_end nor allocates more records than
remain; its record grid is anchored at t = 0 whatever steps came before;
every step attempt of the adaptive engine counts toward simulation.max_steps
and asks whether to give up; an ok run is finite to its estimates; wrong
arguments are TypeErrors or ConfigErrors in heli's words; a second thread
is refused, not corrupted."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import heli
from heli import ConfigError, HeliError

TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}


@pytest.fixture
def tiny() -> heli.Scenario:
    return heli.preset("case_b_proposed").with_(TINY)


def test_a_rollout_never_runs_past_t_end_nor_allocates_beyond_it(tiny) -> None:
    sim = heli.simulator(tiny)
    assert sim.records_remaining == 6
    out = sim.rollout(2**40)  # clamped to what remains, not 8 TB
    assert len(out["t"]) == 6 and out["t"][-1] == pytest.approx(0.05) and sim.time == pytest.approx(0.05)
    assert sim.records_remaining == 0
    assert len(sim.rollout()["t"]) == 0 and sim.time == pytest.approx(0.05)
    with pytest.raises(HeliError, match="reached t_end"):
        sim.step()


def test_step_hands_out_t_end_once_and_stops_there(tiny) -> None:
    sim = heli.simulator(tiny.with_({"simulation.t_end": 3e-4, "simulation.record_dt": 1e-4}))
    times = [sim.step()["t"] for _ in range(4)]
    assert times == pytest.approx([0.0, 1e-4, 2e-4, 3e-4]) and sim.time == pytest.approx(3e-4)
    with pytest.raises(HeliError, match="reached t_end"):
        sim.step()


def test_the_record_grid_is_anchored_at_zero_whatever_steps_came_before(tiny) -> None:
    sim = heli.simulator(tiny)
    sim.step()
    sim.step()  # now at 2e-4 s, off the 0.01 s grid
    t = sim.rollout(3)["t"]
    assert t == pytest.approx([0.01, 0.02, 0.03])
    whole = heli.simulate(tiny)
    again = heli.simulator(tiny)
    again.rollout(1)
    rest = again.rollout()
    assert np.array_equal(rest["x"], whole.x[1:]) and np.array_equal(rest["t"], whole.t[1:])


@pytest.mark.parametrize(("n", "error"), [(-1, ConfigError), (2.5, TypeError), (True, TypeError), ("3", TypeError)])
def test_rollout_counts_are_checked(tiny, n, error) -> None:
    with pytest.raises(error, match="n must be|count of records"):
        heli.simulator(tiny).rollout(n)


def test_a_stiff_dp5_run_spends_its_step_budget_and_says_so(tiny) -> None:
    stiff = tiny.with_({"observer.P11": 5e8, "observer.P12": 5e8, "simulation.integrator": "dp5",
                        "simulation.t_end": 0.01, "simulation.max_steps": 20_000})
    r = heli.simulate(stiff)
    assert r.status == "diverged" and r.metrics["diverged_reason"] == "simulation.max_steps"
    assert r.metrics["diverged_value"] == 20_000


def test_a_stiff_dp5_run_stops_on_cancel(tiny) -> None:
    """The batch runner's cancel reaches inside one of dp5's record intervals."""
    import time

    from heli import _core

    stiff = tiny.with_({"observer.P11": 5e8, "observer.P12": 5e8, "simulation.integrator": "dp5",
                        "simulation.t_end": 0.01})
    done: list = []
    worker = threading.Thread(target=lambda: done.append(_try(lambda: _core.run_batch([stiff.to_json()]))))
    worker.start()
    time.sleep(1.0)
    _core.cancel_batches()
    worker.join(timeout=10)
    assert not worker.is_alive(), "the stiff run did not stop on cancel"
    assert done and isinstance(done[0], BaseException)


def _try(fn):
    try:
        return fn()
    except BaseException as e:  # noqa: BLE001 - the cancellation is what is tested
        return e


def test_an_ok_run_has_finite_estimates(tiny) -> None:
    r = heli.simulate(tiny.with_({"observer.h0": 5e-324}))
    assert r.status == "diverged" and r.metrics["diverged_reason"] == "non_finite"
    assert np.isfinite(r.lambda_hat).all()


def test_a_second_thread_is_refused_not_corrupted(tiny) -> None:
    sim = heli.simulator(tiny.with_({"simulation.t_end": 30.0, "fault.Tf": 10.0}))
    errors: list = []
    started = threading.Event()

    def long_rollout() -> None:
        started.set()
        sim.rollout()

    t = threading.Thread(target=long_rollout)
    t.start()
    started.wait()
    import time

    time.sleep(0.05)
    try:
        sim.step()
    except HeliError as e:
        errors.append(e)
    t.join()
    assert errors and "in use by another thread" in str(errors[0])


@pytest.mark.parametrize("bad", ["case_b_proposed", {"observer": {}}, None, 3])
def test_the_entry_points_reject_what_is_not_a_scenario(bad) -> None:
    for fn in (heli.simulate, heli.simulator):
        with pytest.raises(TypeError, match="needs a heli.Scenario"):
            fn(bad)
    with pytest.raises(TypeError, match="preset name"):
        heli.preset(None)  # type: ignore[arg-type]


def test_preset_names_and_overrides_are_checked(tiny) -> None:
    with pytest.raises(ConfigError, match="did you mean 'case_b_proposed'"):
        heli.preset("case_b_propsed")
    with pytest.raises(TypeError, match="mapping of dotted keys"):
        tiny.with_(["observer.r1", 0.8])  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="a key must be a dotted path"):
        tiny.with_({3: 0.8})  # type: ignore[dict-item]
