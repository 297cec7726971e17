"""The continuous mode's two integrators agree on every preset: the adaptive
Dormand-Prince pair (``simulation.integrator = "dp5"``) against fixed-step
RK4 at a small step, over the records of a short run with the fault in it.

The tolerances are what RK4 at dt = 2.5e-5 reaches on the worst presets,
with a margin of two. On the measured forms the estimator's projection onto
[lam_min, lam_max] and its rate limit are corners that RK4 steps across (its
corner location covers the actuator's only): there its error does not fall
steadily with dt. On exp_b_comparison_measured, the worst, x_hat is 8.7e-5
from the pair at rtol = 1e-12 at dt = 2.5e-5 and 2.8e-6 at 1.25e-5; on
case_4_1_measured 4.7e-6 and 8.2e-6 (2026-12-16). The pair at rtol = 1e-8 is
within 8.9e-6 of its rtol = 1e-12 run there. So the difference bounds RK4's
error, and the second test shows that it is mostly RK4's."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import heli

# 1 s with the fault at 0.5 s: the healthy transient, the fault and its spike.
SHORT = {"simulation.t_end": 1.0, "fault.Tf": 0.5}
RK4 = {"simulation.integrator": "rk4", "simulation.dt": 2.5e-5}
DP5 = {"simulation.integrator": "dp5", "simulation.rtol": 1e-8, "simulation.atol": 1e-9}
# Largest difference over the records: pitch, yaw and their rates, and x_hat
# (rad, rad/s), and lambda_hat (measured worst, exp_b_comparison_measured and
# exp_b_comparison_wind_measured: 2.9e-5, 8.1e-5, 6.4e-6).
STATE_TOL, LAMBDA_TOL = 2e-4, 1.5e-5
CONTINUOUS = [n for n in heli.presets() if heli.preset(n).simulation.mode == "continuous"]


def _pair(name: str) -> tuple[heli.Result, heli.Result]:
    s = heli.preset(name).with_(SHORT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", heli.InertNetworkWarning)
        return heli.simulate(s.with_(RK4)), heli.simulate(s.with_(DP5))


@pytest.mark.parametrize("name", CONTINUOUS)
def test_the_pair_agrees_with_rk4_at_a_small_step(name: str) -> None:
    a, b = _pair(name)
    assert a.status == b.status == "ok"
    np.testing.assert_allclose(a.t, b.t, rtol=0, atol=1e-12)  # the same record instants
    assert np.abs(a.x - b.x).max() < STATE_TOL
    assert np.abs(a.x_hat - b.x_hat).max() < STATE_TOL
    assert np.abs(a.lambda_hat - b.lambda_hat).max() < LAMBDA_TOL


def test_where_they_differ_the_error_is_rk4s() -> None:
    """On the preset where they differ most, the pair is at least 5 times
    closer to its own converged run (rtol = 1e-12) than RK4 is, in pitch, yaw
    and their rates and in x_hat (measured: 20 and 9.8 times)."""
    s = heli.preset("exp_b_comparison_measured").with_(SHORT)
    a, b = _pair("exp_b_comparison_measured")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", heli.InertNetworkWarning)
        ref = heli.simulate(s.with_({**DP5, "simulation.rtol": 1e-12, "simulation.atol": 1e-13}))
    for field in ("x", "x_hat"):
        rk4_error = np.abs(getattr(a, field) - getattr(ref, field)).max()
        dp5_error = np.abs(getattr(b, field) - getattr(ref, field)).max()
        assert dp5_error < rk4_error / 5, (field, dp5_error, rk4_error)
