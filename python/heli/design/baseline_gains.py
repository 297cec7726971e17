"""Gain design of the baselines ``controller.kind = "lqr"`` and ``"pid"``
(docs/baselines.md), with python-control (``pip install 'heli[control]'``).

Both design on the linearisation at level hover of the model the scenario's
controllers know (``scenario.model``, :func:`heli.design.control_system.linearise`),
augmented with the integrals ``I' = y - x_d`` of the two angles:
``xi = [theta, psi, theta', psi', I_theta, I_psi]``, ``xi' = A_a xi + B_a u``.

- :func:`design_lqr`: ``control.lqr(A_a, B_a, Q, R)`` with Bryson's rule:
  ``Q = diag(1 / xi_max^2)``, ``R = diag(1 / u_max^2)``, where the largest
  acceptable angle error is ``error_fraction`` of the reference amplitude
  (0.28, 0.33 rad in the paper), the rate and integral errors are that
  error times and over ``bandwidth`` (rad/s), and u_max is the amplifier's
  24 V (Section V).
- :func:`design_pid`: per axis on the decoupled model (``B(0) D = diag(B(0))``),
  ``control.acker`` places the three poles of ``[theta, theta', I]`` at
  ``-bandwidth``: the same bandwidth as the LQR's weights.

The designed gains are written into the scenario (``[baseline]``): a run
needs no python-control. :func:`with_lqr` / :func:`with_pid` return the
scenario with the design applied."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import Scenario
from .control_system import linearise
from ..errors import ConfigError
from ..io.extras import require

__all__ = ["ERROR_FRACTION", "BANDWIDTH", "U_MAX", "augmented", "bryson_weights", "LqrDesign",
           "PidDesign", "design_lqr", "design_pid", "with_lqr", "with_pid"]

#: Bryson's rule: the largest acceptable angle error, as a fraction of the
#: reference amplitude (5 %: 14 mrad of pitch, 17 mrad of yaw in the paper).
ERROR_FRACTION = 0.05
#: The loop bandwidth (rad/s) the weights and the PID's poles aim at: ten
#: times the paper's reference frequency of 1 rad/s.
BANDWIDTH = 10.0
#: The largest command (V): the Aero 2's amplifier range of Section V.
U_MAX = 24.0


def augmented(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """``(A_a, B_a)``: the linearisation at level hover of ``scenario.model``
    with the two angle integrals appended (6 states, 2 inputs)."""
    lin = linearise(scenario, params="model")
    a = np.zeros((6, 6))
    a[:4, :4] = lin.A
    a[4, 0] = a[5, 1] = 1.0
    b = np.zeros((6, 2))
    b[:4] = lin.B
    return a, b


def _check(name: str, value: float) -> float:
    if not (np.isfinite(value) and value > 0):
        raise ConfigError(name, value, f"{name} must be > 0, got {value!r}")
    return float(value)


def bryson_weights(scenario: Scenario, *, error_fraction: float = ERROR_FRACTION,
                   bandwidth: float = BANDWIDTH, u_max: float = U_MAX) -> tuple[np.ndarray, np.ndarray]:
    """``(Q, R)`` by Bryson's rule: ``Q = diag(1 / xi_max^2)`` with
    ``e = error_fraction * reference.amplitude`` and ``xi_max = [e, e w, e / w]``
    (w = ``bandwidth``), ``R = I / u_max^2``."""
    f = _check("error_fraction", error_fraction)
    w = _check("bandwidth", bandwidth)
    u = _check("u_max", u_max)
    e = f * np.asarray(scenario.reference.amplitude, dtype=float)
    if not np.all(e > 0):
        raise ConfigError("reference.amplitude", list(scenario.reference.amplitude),
                          "Bryson's rule needs a nonzero reference amplitude on both axes")
    xi_max = np.concatenate([e, e * w, e / w])
    return np.diag(1.0 / xi_max**2), np.eye(2) / u**2


@dataclass(frozen=True)
class LqrDesign:
    """An LQR design: the gain K (2 x 6), the Riccati solution S, the
    closed-loop poles eig(A_a - B_a K) and the problem it solves."""

    K: np.ndarray
    S: np.ndarray
    poles: np.ndarray
    A: np.ndarray
    B: np.ndarray
    Q: np.ndarray
    R: np.ndarray


@dataclass(frozen=True)
class PidDesign:
    """A PID design: the gains per axis (V/rad, V/(rad s), V s/rad) and the
    poles each axis's loop was placed at."""

    kp: tuple[float, float]
    ki: tuple[float, float]
    kd: tuple[float, float]
    poles: tuple[float, ...]


def design_lqr(scenario: Scenario, *, error_fraction: float = ERROR_FRACTION,
               bandwidth: float = BANDWIDTH, u_max: float = U_MAX) -> LqrDesign:
    """The LQR with integral action for ``scenario`` (module docstring).

    Parameters
    ----------
    scenario : Scenario
        Its ``model`` is linearised at level hover, its reference amplitude
        scales the weights.
    error_fraction : float, optional
        Bryson's rule: the largest acceptable angle error as a fraction of
        the reference amplitude.
    bandwidth : float, optional
        The loop bandwidth the weights aim at, rad/s.
    u_max : float, optional
        The largest command, V.

    Returns
    -------
    LqrDesign
        The gain K (2 x 6), the Riccati solution, the closed-loop poles and
        the weights and model it was designed with.

    Raises
    ------
    MissingDependencyError
        python-control is not installed (the ``[control]`` extra).
    ConfigError
        A weight that is not a positive number.
    """
    (control,) = require("heli.design.baseline_gains.design_lqr", "control", "control")
    a, b = augmented(scenario)
    q, r = bryson_weights(scenario, error_fraction=error_fraction, bandwidth=bandwidth, u_max=u_max)
    k, s, poles = control.lqr(a, b, q, r)
    return LqrDesign(K=np.asarray(k), S=np.asarray(s), poles=np.asarray(poles), A=a, B=b, Q=q, R=r)


def design_pid(scenario: Scenario, *, bandwidth: float = BANDWIDTH) -> PidDesign:
    """A PID per axis for ``scenario`` with the decoupler on: the three
    poles of each axis's ``[angle, rate, integral]`` loop at ``-bandwidth``.

    Parameters
    ----------
    scenario : Scenario
        Its ``model`` is linearised at level hover.
    bandwidth : float, optional
        Where the poles go, rad/s.

    Returns
    -------
    PidDesign
        The gains kp, ki, kd per axis (pitch, yaw) and the poles.

    Raises
    ------
    MissingDependencyError
        python-control is not installed (the ``[control]`` extra).
    ConfigError
        ``bandwidth`` is not a positive number.
    """
    (control,) = require("heli.design.baseline_gains.design_pid", "control", "control")
    w = _check("bandwidth", bandwidth)
    a, b = augmented(scenario)
    gains = []
    for axis in (0, 1):
        rows = [axis, 2 + axis, 4 + axis]  # angle, rate, integral
        a3 = a[np.ix_(rows, rows)]
        # The decoupled input gain: B(0) D = diag(B(0)).
        b3 = np.array([[0.0], [b[2 + axis, axis]], [0.0]])
        gains.append(np.asarray(control.acker(a3, b3, [-w] * 3)).ravel())  # [kp, kd, ki]
    kp, kd, ki = (tuple(float(g[i]) for g in gains) for i in range(3))
    return PidDesign(kp=kp, ki=ki, kd=kd, poles=(-w,) * 3)  # type: ignore[arg-type]


def with_lqr(scenario: Scenario, design: LqrDesign | None = None, **options: Any) -> Scenario:
    """``scenario`` with ``controller.kind = "lqr"`` and the design's K.

    Parameters
    ----------
    scenario : Scenario
        The scenario to run the LQR in.
    design : LqrDesign, optional
        The design; by default :func:`design_lqr` of ``scenario``.
    **options
        Passed to :func:`design_lqr` when no design is given.

    Returns
    -------
    Scenario
        A new scenario whose run needs no python-control.
    """
    d = design or design_lqr(scenario, **options)
    return scenario.with_({"controller.kind": "lqr", "baseline.lqr_k": [list(row) for row in d.K]})


def with_pid(scenario: Scenario, design: PidDesign | None = None, **options: Any) -> Scenario:
    """``scenario`` with ``controller.kind = "pid"`` and the design's gains
    (the decoupler on).

    Parameters
    ----------
    scenario : Scenario
        The scenario to run the PID in.
    design : PidDesign, optional
        The design; by default :func:`design_pid` of ``scenario``.
    **options
        Passed to :func:`design_pid` when no design is given.

    Returns
    -------
    Scenario
        A new scenario whose run needs no python-control.
    """
    d = design or design_pid(scenario, **options)
    return scenario.with_({"controller.kind": "pid", "baseline.kp": d.kp, "baseline.ki": d.ki,
                           "baseline.kd": d.kd, "baseline.decoupler": True})
