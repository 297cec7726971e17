"""The design of the fault-tolerant LQ servo ``controller.kind = "ftlqr"``
(docs/ftc-machine.md, "C2"), with scipy (``pip install 'heli[control]'``),
from the scenario's model and its rotor constants.

The model is the core's linearisation at level hover
(:func:`heli._core.ftc_design_model`): states ``[x1, x2, f, va]`` (angles,
rates, thrusts, amplifier voltages) with the integrals of ``x1 - x_d``, input
the amplifier command v, discretised by a zero-order hold at the run's
sample period T. The rules, each from the model:

- Bryson's rule: the angle error ``e = err_frac`` of the reference amplitude,
  the rate error ``e w_b``, the integral ``e / w_b``, the thrusts and
  voltages weighted lightly (1e-3 of ``f_max = |B0^-1| e w_b^2``), the command
  by ``v_max = 2 f_max``; ``w_b = bw_factor a_m`` (a_m the rotor's pole).
- The overdrive weight ``(v - f)^T W (v - f)``, ``W = (Rm i_od)^-2``, i_od found by
  bisection so that the largest thrust gain ``K_f,ii`` is ``kf_target`` (< 1:
  with a rotor that has no lag the tachometer reads the last command and
  ``v_k = -K_f v_(k-1) + ...`` must stay stable).
- The LQ gain from the discrete Riccati equation of the cost sampled at T.
- The steady-state Kalman filter on the model with a random-walk
  acceleration disturbance, measuring ``[h_hat y_f, f]``: the encoder noise
  ``q^2 / 12 + sigma^2`` of ``[sensor]``, the thrust noise ``thrust_noise``,
  the thrust's process noise ``thrust_noise thrust_bw`` (the filter follows
  the tachometer), the disturbance's intensity ``r kf_bw^6`` with
  ``kf_bw = kf_bw_factor a_m``.

:func:`with_ftlqr` writes the design into ``[ftlqr]`` (to 10 significant
digits, as the presets store it): a run needs no scipy."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from ..config import Scenario
from ..io.extras import require

__all__ = ["FtlqrDesign", "design_model", "design_ftlqr", "ftlqr_overrides", "with_ftlqr",
           "MEASUREMENT_FLOOR", "DIGITS"]

#: The smallest angle noise (rad) the filter assumes: an ideal sensor would
#: make its measurement covariance singular.
MEASUREMENT_FLOOR = 1e-5
#: Significant digits of the stored design (the presets' literals).
DIGITS = 10


@dataclass(frozen=True)
class FtlqrDesign:
    """The LQ gain ``K`` (2 x 8) and ``Ki`` (2 x 2), the Kalman gain ``L``
    (10 x 4), the overdrive current ``i_od`` (A) the bisection found, the
    closed-loop poles of the servo and of the filter (discrete), and the
    sample rate (Hz) it is for."""

    K: np.ndarray
    Ki: np.ndarray
    L: np.ndarray
    i_od: float
    poles: np.ndarray
    filter_poles: np.ndarray
    sample_rate: float


def design_model(scenario: Scenario) -> dict[str, Any]:
    """The core's design model of ``scenario.model`` (arrays as numpy)."""
    m = _core.ftc_design_model(scenario.model.to_json())
    return {k: (np.asarray(v, dtype=float) if isinstance(v, list) else v) for k, v in m.items()}


def _c2d(a: np.ndarray, b: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """The zero-order hold of ``(a, b)`` over ``period``."""
    (linalg,) = require("heli.design.ftlqr", "control", "scipy.linalg")
    n, k = b.shape
    m = np.zeros((n + k, n + k))
    m[:n, :n], m[:n, n:] = a, b
    e = linalg.expm(m * period)
    return e[:n, :n], e[:n, n:]


def _servo(model: dict[str, Any], scenario: Scenario, period: float, i_od: float) -> np.ndarray:
    """The LQ gain ``[K | Ki]`` (2 x 10) for the overdrive current ``i_od``."""
    (linalg,) = require("heli.design.ftlqr", "control", "scipy.linalg")
    cfg = scenario.ftlqr
    a = np.zeros((10, 10))
    a[:8, :8] = model["A"][:8, :8]
    a[8:, 0:2] = np.eye(2)
    b = np.vstack([model["B"][:8], np.zeros((2, 2))])
    ad, bd = _c2d(a, b, period)
    bw = cfg.bw_factor * model["a_m"]
    e = cfg.err_frac * np.asarray(scenario.reference.amplitude, dtype=float)
    f_max = np.abs(np.linalg.inv(model["b0"])) @ (e * bw ** 2)
    q = np.diag(np.concatenate([1 / e ** 2, 1 / (e * bw) ** 2, 1e-3 / f_max ** 2, 1e-3 / f_max ** 2,
                                1 / (e / bw) ** 2]))
    r = np.diag(1 / (2 * f_max) ** 2)
    w = np.eye(2) / (scenario.model.rotor.Rm * i_od) ** 2
    cf = np.zeros((2, 10))
    cf[:, 4:6] = np.eye(2)
    q, r, n = q + cf.T @ w @ cf, r + w, -cf.T @ w
    p = linalg.solve_discrete_are(ad, bd, q * period, r * period, s=n * period)
    return np.linalg.solve(r * period + bd.T @ p @ bd, bd.T @ p @ ad + n.T * period)


def _overdrive(model: dict[str, Any], scenario: Scenario, period: float) -> float:
    """The overdrive current (A) whose largest thrust gain is ``kf_target``: bisection in log."""
    lo, hi = np.log(1e-4), np.log(10.0)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        k = _servo(model, scenario, period, float(np.exp(mid)))
        if np.max(np.diag(k[:, 4:6])) > scenario.ftlqr.kf_target:
            hi = mid
        else:
            lo = mid
    return float(np.exp(lo))


def _kalman(model: dict[str, Any], scenario: Scenario, period: float) -> tuple[np.ndarray, np.ndarray]:
    """The steady-state Kalman filter's gain (10 x 4) and its poles."""
    (linalg,) = require("heli.design.ftlqr", "control", "scipy.linalg")
    cfg, sensor = scenario.ftlqr, scenario.sensor
    ad, _ = _c2d(model["A"], model["B"], period)
    c = np.zeros((4, 10))
    c[0:2, 0:2] = c[2:4, 4:6] = np.eye(2)
    q_enc = np.asarray(sensor.resolution, dtype=float)
    noise = np.maximum(np.sqrt(q_enc ** 2 / 12 + np.asarray(sensor.noise, dtype=float) ** 2), MEASUREMENT_FLOOR)
    w = np.zeros(10)
    w[4:6] = (cfg.thrust_noise * cfg.thrust_bw) ** 2
    w[8:10] = noise ** 2 * period * (cfg.kf_bw_factor * model["a_m"]) ** 6
    qk = np.diag(w) * period + 1e-14 * np.eye(10)
    rk = np.diag(np.concatenate([noise ** 2, [cfg.thrust_noise ** 2] * 2]))
    pk = linalg.solve_discrete_are(ad.T, c.T, qk, rk)
    gain = pk @ c.T @ np.linalg.inv(c @ pk @ c.T + rk)
    return gain, np.linalg.eigvals(ad - ad @ gain @ c)


def design_ftlqr(scenario: Scenario, sample_rate: float | None = None) -> FtlqrDesign:
    """The design for ``scenario`` (module docstring) at ``sample_rate`` (Hz;
    default ``simulation.sample_rate``), with its ``[ftlqr]`` constants."""
    rate = float(sample_rate or scenario.simulation.sample_rate)
    period = 1.0 / rate
    model = design_model(scenario)
    i_od = _overdrive(model, scenario, period)
    k = _servo(model, scenario, period, i_od)
    gain, filter_poles = _kalman(model, scenario, period)
    a = np.zeros((10, 10))
    a[:8, :8], a[8:, 0:2] = model["A"][:8, :8], np.eye(2)
    ad, bd = _c2d(a, np.vstack([model["B"][:8], np.zeros((2, 2))]), period)
    return FtlqrDesign(K=k[:, :8], Ki=k[:, 8:], L=gain, i_od=i_od, poles=np.linalg.eigvals(ad - bd @ k),
                       filter_poles=filter_poles, sample_rate=rate)


def _rounded(a: np.ndarray) -> list:
    return json.loads(json.dumps([[float(f"{v:.{DIGITS}g}") for v in row] for row in np.asarray(a)]))


def ftlqr_overrides(design: FtlqrDesign) -> dict[str, Any]:
    """The design as scenario overrides (``[ftlqr]`` and the sample rate), to
    :data:`DIGITS` significant digits."""
    return {"controller.kind": "ftlqr", "ftlqr.k": _rounded(design.K), "ftlqr.ki": _rounded(design.Ki),
            "ftlqr.kalman": _rounded(design.L), "ftlqr.sample_rate": design.sample_rate,
            "simulation.sample_rate": design.sample_rate}


def with_ftlqr(scenario: Scenario, design: FtlqrDesign | None = None,
               sample_rate: float | None = None) -> Scenario:
    """``scenario`` with ``controller.kind = "ftlqr"`` and the design
    (:func:`design_ftlqr` at ``sample_rate`` if none is given)."""
    return scenario.with_(ftlqr_overrides(design or design_ftlqr(scenario, sample_rate)))
