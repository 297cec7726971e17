"""Robustness (issue 29): the real-time classes of the core
(``heli._core.Controller``, ``PlantSim``) take every vector as a tuple, a
list or a 1-D array of numbers (numpy of any real dtype, contiguous or not)
with the same result, and refuse bools, strings, mappings, wrong lengths
and shapes with a TypeError saying what was expected; a non-finite command
or time is a HeliError, never 0 V, a NaN or a clamp."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import heli
from heli._core import PlantSim
from heli.errors import HeliError

SCENARIO = heli.measured(heli.preset("case_1_1"))


def _forms(values: list[float]) -> list[object]:
    """The same numbers as every array-like the classes take."""
    strided = np.zeros(2 * len(values))
    strided[::2] = values
    return [tuple(values), list(values), np.array(values), np.array(values, dtype=np.float32),
            strided[::2], np.array(values)[::-1][::-1], [np.float64(v) for v in values],
            np.array(values, dtype=object)]


def _steps(y: object) -> tuple[float, float]:
    c = heli.controller(SCENARIO)
    c.step(0.0, (0.0, 0.0))
    return c.step(0.002, y)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0, width=32), min_size=2, max_size=2))
def test_every_array_like_steps_the_same(y) -> None:
    results = [_steps(form) for form in _forms(y)]
    assert all(r == results[0] for r in results), results


def test_integers_of_numpy_and_python_are_numbers() -> None:
    assert _steps((0, 0)) == _steps(np.array([0, 0], dtype=np.int16)) == _steps([np.uint8(0), 0])


BAD_VECTORS = [(True, False), [0.0, True], np.array([True, False]), [np.bool_(True), 0.0], "ab", b"ab",
               {0: 0.0, 1: 0.0}, {0.0, 1.0}, None, 0.5, (0.1,), (0.1, 0.2, 0.3), np.zeros((2, 1)),
               np.zeros((1, 2)), np.zeros(3), ["0.1", 0.2], [None, 0.0], [[0.1], [0.2]],
               [1j, 0.0], np.array([1j, 0.0]), np.array(["a", "b"])]


@pytest.mark.parametrize("bad", BAD_VECTORS, ids=repr)
def test_anything_else_is_a_type_error_saying_what_was_expected(bad) -> None:
    c = heli.controller(SCENARIO)
    with pytest.raises(TypeError, match=r"Controller.step: y_measured must be 2 numbers \(a tuple, list or 1-D"):
        c.step(0.0, bad)
    with pytest.raises(TypeError, match="hold must be 2 numbers"):
        c.step(0.0, (0.0, 0.0), hold=bad if bad is not None else "x")
    with pytest.raises(TypeError, match="Controller.actuate: u must be 2 numbers"):
        c.actuate(bad)
    with pytest.raises(TypeError, match="PlantSim.actuate: u must be 2 numbers"):
        PlantSim(SCENARIO.to_json()).actuate(bad)


@pytest.mark.parametrize("t", [True, False, "0", None, [0.0], np.array([0.0]), 1j])
def test_a_time_is_a_number_not_a_bool(t) -> None:
    c = heli.controller(SCENARIO)
    with pytest.raises(TypeError, match="t must be a number"):
        c.step(t, (0.0, 0.0))
    with pytest.raises(TypeError, match="t must be a number"):
        c.reference(t)


@pytest.mark.parametrize("u", [(math.nan, 0.0), (0.0, math.inf), [-math.inf, 1.0], np.array([math.nan] * 2)])
def test_a_non_finite_command_is_an_error_not_zero_volts(u) -> None:
    c = heli.controller(SCENARIO)
    with pytest.raises(HeliError, match="Controller.actuate: u must be finite"):
        c.actuate(u)
    with pytest.raises(HeliError, match="PlantSim.actuate: u must be finite"):
        PlantSim(SCENARIO.to_json()).actuate(u)


@pytest.mark.parametrize("t", [math.nan, math.inf, -math.inf])
def test_a_non_finite_time_is_an_error_not_nan(t) -> None:
    c = heli.controller(SCENARIO)
    for call in (c.reference, c.fault_gain, lambda t: c.divergence(t, (0.0,) * 4, (0.0, 0.0))):
        with pytest.raises(HeliError, match="t must be finite"):
            call(t)
    with pytest.raises(HeliError, match="non-finite input"):
        c.step(t, (0.0, 0.0))


def test_the_plant_takes_array_likes_too() -> None:
    p = PlantSim(SCENARIO.to_json())
    p.state = np.array([0.1, 0.0, 0.0, 0.0], dtype=np.float32)
    assert p.state == pytest.approx((0.1, 0.0, 0.0, 0.0))
    assert p.derivative(np.zeros(4), [1.0, 1.0]) == p.derivative((0.0,) * 4, (1.0, 1.0))
    p.advance(np.array([1.0, 1.0]), np.float64(0.01))
    for bad in ([True, 0, 0, 0], np.zeros(3), "abcd"):
        with pytest.raises(TypeError, match="PlantSim.state must be 4 numbers"):
            p.state = bad
    with pytest.raises(TypeError, match="duration must be a number"):
        p.advance((1.0, 1.0), True)


def test_an_ok_run_has_finite_estimates() -> None:
    """Item 11: h0 = 5e-324 makes lambda_hat infinite; such a run is diverged, not ok."""
    result = heli.simulate(heli.preset("case_1_1").with_({"observer.h0": 5e-324, "simulation.t_end": 0.2,
                                                          "fault.Tf": 0.1}))
    assert result.status == "diverged" and result.metrics["diverged_reason"] == "non_finite"
    assert np.isfinite(result.lambda_hat).all()
