"""The plant (1)-(2) of the Rust core against scipy.

``heli.open_loop(plant, x0, u, dt)`` integrates the plant alone by classical
RK4 with step dt, the voltage u[k] (n x 2) applied directly to the rotors
(no dead zone, no saturation) and held constant over step k. Here the same
equations are written out a third time, straight from the paper's (1)-(2),
independently of the Rust core and of ``tests/reference_impl.py``, and
integrated by scipy's DOP853 interval by interval with the held voltage.

(a) open_loop agrees with the scipy solution to about 1e-8;
(b) open_loop converges with order 4 as dt is halved.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import heli  # noqa: E402  (after scipy, as the tests need both)

# --------------------------------------------------------------------------
# tolerances
# --------------------------------------------------------------------------
#: Accuracy of the "exact" solution: DOP853 at these tolerances is accurate to
#: ~1e-12 per interval; restarted on each of a few thousand ZOH intervals it
#: stays ~1e-11, three orders below OPEN_LOOP_TOL.
SCIPY_RTOL = 1e-12
SCIPY_ATOL = 1e-13

#: Step of the open_loop runs of (a). The plant's time scales are ~1 s
#: (gravity / stiffness frequency ~1 rad/s, damping ~0.3 1/s, rates of a few
#: rad/s), so RK4's global error at 2 ms is C * dt^4 <~ 1e-11 (a numpy RK4 of
#: the same equations lands within 5e-13 of scipy on these cases), well below
#: OPEN_LOOP_TOL: a mismatch above it means a different model, not RK4 error.
OPEN_LOOP_DT = 2e-3

#: rtol and atol (rad, rad/s) of open_loop against scipy in (a): the RK4
#: truncation error at OPEN_LOOP_DT (~1e-11) plus the scipy error (~1e-11),
#: with a margin of ~100 for round-off accumulated over the 1500 steps. A
#: single wrong coefficient or coupling term shows as >= 1e-5 (see
#: test_coupling_terms_are_visible).
OPEN_LOOP_TOL = 1e-8

#: Band for the observed order log2(e(dt)/e(dt/2)) of (b). Classical RK4 is
#: 4th order; at the chosen steps (omega*dt <= 0.1) the next error term
#: changes the ratio 16 by a few percent, i.e. the order by ~0.05.
ORDER_BAND = (3.8, 4.2)

#: Coarsest step of (b): large enough that the RK4 error at dt/4 (~3e-8 to
#: 1e-6 for these cases) is far above the fine solution's error (<~1e-11,
#: checked in the test) and round-off, small enough to be in the asymptotic
#: regime (a numpy RK4 gives orders 3.99-4.02 at 0.2, 0.1, 0.05).
CONVERGENCE_DT = 0.2

PLANT_KEYS = ("m", "G", "l", "Jp", "Jy", "Kpp", "Kpy", "Kyp", "Kyy",
              "Dpp", "Dyy", "Ksp", "gravity", "uncertainty")


def _params(plant) -> dict:
    """The plant parameters by name (a heli.PlantParams dataclass)."""
    return {k: getattr(plant, k) for k in PLANT_KEYS}


def plant_rhs(p: dict, x: np.ndarray, v: np.ndarray, coupling: bool = True) -> np.ndarray:
    """x' for x = [theta, psi, theta', psi'] and voltages v = [Vpp, Vyy], from (1)-(2):

    (Jp + m l^2) theta'' = Kpp Vpp + Kpy Vyy - m G l cos(theta) - Dpp theta'
                           - m l^2 psi'^2 cos(theta) sin(theta)   [- Ksp theta]
    (Jy + m l^2 cos^2(theta)) psi'' = Kyp Vpp + Kyy Vyy - Dyy psi'
                           + 2 m l^2 theta' psi' cos(theta) sin(theta)

    with the gravity term switched by ``gravity``, the stiffness ``Ksp``
    (absent from (1), 0 in the paper set) and docs/model.md's DeltaA,
    a * [tanh(theta') cos(psi), sin(theta) tanh(psi')], added to the
    accelerations. ``coupling=False`` drops the m l^2 velocity terms (only
    used to show that the test sees them).
    """
    theta, psi, dtheta, dpsi = x
    vp, vy = v
    m, G, l = p["m"], p["G"], p["l"]
    ml2 = m * l ** 2
    cs = math.cos(theta) * math.sin(theta)
    k = 1.0 if coupling else 0.0
    grav = m * G * l * math.cos(theta) if p["gravity"] else 0.0
    torque_p = (p["Kpp"] * vp + p["Kpy"] * vy - grav - p["Ksp"] * theta
                - p["Dpp"] * dtheta - k * ml2 * dpsi ** 2 * cs)
    torque_y = (p["Kyp"] * vp + p["Kyy"] * vy - p["Dyy"] * dpsi
                + k * 2.0 * ml2 * dtheta * dpsi * cs)
    ddtheta = torque_p / (p["Jp"] + ml2)
    ddpsi = torque_y / (p["Jy"] + ml2 * math.cos(theta) ** 2)
    a = p["uncertainty"]
    ddtheta += a * math.tanh(dtheta) * math.cos(psi)
    ddpsi += a * math.sin(theta) * math.tanh(dpsi)
    return np.array([dtheta, dpsi, ddtheta, ddpsi])


def scipy_zoh(p: dict, x0, u: np.ndarray, dt: float, coupling: bool = True) -> np.ndarray:
    """The exact (DOP853) solution with u[k] held on [k dt, (k+1) dt]; shape (n+1, 4)."""
    x = np.empty((len(u) + 1, 4))
    x[0] = x0
    for k, v in enumerate(u):
        sol = solve_ivp(lambda _t, s: plant_rhs(p, s, v, coupling), (k * dt, (k + 1) * dt),
                        x[k], method="DOP853", rtol=SCIPY_RTOL, atol=SCIPY_ATOL)
        assert sol.success, sol.message
        x[k + 1] = sol.y[:, -1]
    return x


def voltages(kind: str, n: int, dt: float) -> np.ndarray:
    """Voltage sequences (n x 2) that drive both rotors, so that the cross
    gains Kpy, Kyp and the velocity coupling all act."""
    t = np.arange(n) * dt
    if kind == "sines":
        vp = 12.0 + 10.0 * np.sin(2.0 * t)
        vy = -8.0 * np.cos(3.0 * t) + 4.0 * np.sin(7.0 * t)
    elif kind == "steps":  # a staircase: discontinuities at interval boundaries
        level = np.floor(t / 0.25).astype(int)
        vp = np.array([20.0, -5.0, 15.0, 24.0, 0.0, -12.0])[level % 6]
        vy = np.array([-10.0, 18.0, 0.0, -24.0, 6.0, 12.0])[level % 6]
    else:  # random held values
        rng = np.random.default_rng(7)
        vp = np.repeat(rng.uniform(-24, 24, n // 50 + 1), 50)[:n]
        vy = np.repeat(rng.uniform(-24, 24, n // 50 + 1), 50)[:n]
    return np.column_stack([vp, vy])


CASES = [
    # (plant set, x0, voltage kind, horizon)
    ("paper", [0.0, 0.0, 0.0, 0.0], "sines", 3.0),
    ("paper", [0.3, -0.5, 2.0, -6.0], "steps", 3.0),
    ("aero2", [0.0, 0.0, 0.0, 0.0], "sines", 3.0),
    ("aero2", [-0.4, 1.0, -3.0, 8.0], "random", 3.0),
]


def _plant(name: str):
    return heli.PlantParams.paper() if name == "paper" else heli.PlantParams.aero2()


@pytest.mark.parametrize("plant_name, x0, kind, horizon", CASES,
                         ids=[f"{c[0]}-{c[2]}-x0={'rest' if not any(c[1]) else 'moving'}"
                              for c in CASES])
def test_open_loop_matches_scipy(plant_name, x0, kind, horizon):
    """(a) open_loop's RK4 against DOP853 of (1)-(2) written out here."""
    plant = _plant(plant_name)
    dt = OPEN_LOOP_DT
    n = int(round(horizon / dt))
    u = voltages(kind, n, dt)
    x = np.asarray(heli.open_loop(plant, np.asarray(x0, float), u, dt))
    assert x.shape == (n + 1, 4)
    assert np.all(np.isfinite(x))
    np.testing.assert_array_equal(x[0], x0)
    x_ref = scipy_zoh(_params(plant), x0, u, dt)
    np.testing.assert_allclose(x, x_ref, rtol=OPEN_LOOP_TOL, atol=OPEN_LOOP_TOL)


def test_open_loop_with_uncertainty():
    """(a) with docs/model.md's DeltaA switched on (plant.uncertainty = a)."""
    plant = dataclasses.replace(heli.PlantParams.paper(), uncertainty=0.5)
    dt = OPEN_LOOP_DT
    n = int(round(2.0 / dt))
    x0 = [0.2, -0.3, 1.0, -2.0]
    u = voltages("sines", n, dt)
    x = np.asarray(heli.open_loop(plant, np.asarray(x0, float), u, dt))
    x_ref = scipy_zoh(_params(plant), x0, u, dt)
    np.testing.assert_allclose(x, x_ref, rtol=OPEN_LOOP_TOL, atol=OPEN_LOOP_TOL)


def test_coupling_terms_are_visible():
    """The cases of (a) are sensitive to the m l^2 velocity coupling: dropping
    it moves the trajectory by far more than OPEN_LOOP_TOL (no heli needed)."""
    p = _params(heli.PlantParams.paper())
    dt = 0.01
    n = 300
    x0 = [0.3, -0.5, 2.0, -6.0]
    u = voltages("steps", n, dt)
    with_c = scipy_zoh(p, x0, u, dt)
    without = scipy_zoh(p, x0, u, dt, coupling=False)
    assert np.max(np.abs(with_c - without)) > 1e3 * OPEN_LOOP_TOL


@pytest.mark.parametrize("plant_name", ["paper", "aero2"])
def test_rk4_fourth_order(plant_name):
    """(b) errors of open_loop at dt, dt/2, dt/4 (u constant) against a fine
    DOP853 solution shrink by ~16 per halving."""
    plant = _plant(plant_name)
    p = _params(plant)
    x0 = np.array([0.2, -0.4, 1.5, -4.0])
    v = np.array([14.0, -9.0])
    horizon = 4.0
    coarse_times = np.arange(int(round(horizon / CONVERGENCE_DT)) + 1) * CONVERGENCE_DT

    def exact(rtol, atol):
        sol = solve_ivp(lambda _t, s: plant_rhs(p, s, v), (0.0, horizon), x0, method="DOP853",
                        rtol=rtol, atol=atol, t_eval=coarse_times)
        assert sol.success
        return sol.y.T

    x_exact = exact(1e-13, 1e-14)
    # an upper bound on the fine solution's error: its distance to a 10x looser one
    exact_error = np.max(np.abs(exact(1e-12, 1e-13) - x_exact))
    errors = []
    for refine in (1, 2, 4):
        dt = CONVERGENCE_DT / refine
        n = int(round(horizon / dt))
        u = np.tile(v, (n, 1))
        x = np.asarray(heli.open_loop(plant, x0, u, dt))
        errors.append(np.max(np.abs(x[::refine] - x_exact)))
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert errors[2] > 100 * exact_error, f"errors {errors} too small to measure the order"
    for order in orders:
        assert ORDER_BAND[0] <= order <= ORDER_BAND[1], (errors, orders)
