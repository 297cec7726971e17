"""The identification: least squares on simulated trajectories
(``scipy.optimize.least_squares``, heli's core as the simulator), in two
stages: the rotors from their speeds and currents, then the body from its
angles under the fitted rotors.

Residuals are each channel's error over the measured channel's range, so a
channel's sum of squares is n NRMSE^2 and channels of different units weigh
alike. For an experiment that starts at rest on a stop and leaves it, the
body stage adds the lift-off time as one more residual,
``sqrt(n) liftoff_weight (t_predicted - t_measured)`` per second: with the
default weight 1, a lift-off 0.1 s off costs as much as a pitch NRMSE of
10 % over the record. It is what tells the thrust from a bias that holds
the body down, which the swing alone identifies only in combination
(docs/identification.md).

Each free parameter gets a standard error from the Jacobian at the optimum,
``sqrt(diag(s^2 (J'J)^-1))``, and an effective one that allows for
correlated residuals (model error, not white noise): multiplied by
``sqrt((1 + rho) / (1 - rho))``, rho the residuals' lag-1 autocorrelation.
A parameter the data do not move (its Jacobian column below
:data:`INSENSITIVE` of the largest) is not identifiable: it is held at its
start, reported, and the stage is fitted again without it. A pair whose
correlation exceeds :data:`COLLINEAR` is reported as identified only in
combination.

A parameter that ends on one of its bounds is retried once from inside
(:func:`_retry_from_inside`): the trust region starts a parameter that
starts on a bound 1e-10 from it, where its steps are scaled by that
distance, and round-off alone then decides whether it ever leaves
(docs/identification.md, "Numerics")."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..config import PlantParams
from ..errors import ConfigError, DivergedError
from ..io.extras import require
from .experiment import Experiment
from .metrics import liftoff
from .model import Sensors, predict
from .start import balance_start
from .parameters import BODY_DEFAULT, ROTOR_DEFAULT, bounds_of, get, scale_of, stage_of, with_values

__all__ = ["StageFit", "fit_stage", "fit_stages", "INSENSITIVE", "COLLINEAR", "ROTOR_WINDOW"]

#: A parameter whose Jacobian column is below this share of the largest is
#: not identifiable from the data.
INSENSITIVE = 1e-6
#: A correlation beyond this (in absolute value) between two estimates: the
#: data identify them only in combination.
COLLINEAR = 0.99
#: The rotor stage fits each experiment's first seconds (its transient and
#: the start of its steady state).
ROTOR_WINDOW = 3.0
#: Relative finite-difference step of the Jacobian.
DIFF_STEP = 1e-6
#: The most evaluations of the residual a stage may make (its Jacobians
#: included); a stage that needs more reports that it did not converge.
MAX_NFEV = 200


@dataclass
class StageFit:
    """One stage's outcome: ``free`` (fitted), ``values``, ``stderr``
    (naive) and ``stderr_effective``, ``correlation`` (free x free),
    ``not_identifiable`` {name: reason}, ``combinations`` [(a, b, r)],
    ``cost`` (half the sum of squares), ``nfev``, ``seconds``."""

    stage: str
    free: list[str]
    values: dict[str, float]
    stderr: dict[str, float]
    stderr_effective: dict[str, float]
    correlation: np.ndarray
    not_identifiable: dict[str, str] = field(default_factory=dict)
    combinations: list[tuple[str, str, float]] = field(default_factory=list)
    cost: float = 0.0
    nfev: int = 0
    seconds: float = 0.0
    message: str = ""


def _range(values: np.ndarray) -> float:
    r = float(np.nanmax(values) - np.nanmin(values))
    return r if r > 0 else 1.0


def _channels(stage: str, e: Experiment) -> list[tuple[str, int | None]]:
    """The (channel, column) pairs a stage fits in an experiment: the rotors
    that ran for the rotor stage, the angles that moved for the body's."""
    if stage == "rotor":  # the rotors that were driven
        return [(name, j) for name in ("speed", "current") if name in e.measured for j in (0, 1)
                if np.any(e.u[:, j] != 0) and not np.isnan(e.measured[name][:, j]).all()
                and np.ptp(e.measured[name][:, j]) > 0]
    return [(name, None) for name in ("pitch", "yaw") if name in e.measured and np.ptp(e.measured[name]) > 0
            and not (name == "yaw" and e.yaw_locked)]


def _residuals(stage: str, plant: PlantParams, sensors: Sensors, experiments: Sequence[Experiment],
               liftoff_weight: float) -> np.ndarray:
    out = []
    for e in experiments:
        if stage == "rotor":
            e = e.window(min(ROTOR_WINDOW, e.duration))
        pred = predict(plant, e, sensors).channels
        for name, j in _channels(stage, e):
            m = e.measured[name] if j is None else e.measured[name][:, j]
            p = pred[name] if j is None else pred[name][:, j]
            out.append((p - m) / _range(m))
        if stage == "body" and liftoff_weight > 0 and "pitch" in e.measured:
            out.append(_liftoff_residual(e, pred["pitch"], liftoff_weight))
    r = np.concatenate(out) if out else np.zeros(0)
    if not np.isfinite(r).all():
        raise DivergedError("the prediction left the finite numbers")
    return r


def _liftoff_residual(e: Experiment, predicted: np.ndarray, weight: float) -> np.ndarray:
    """The lift-off datum (module docstring); none where the body never left."""
    q = e.pitch_resolution
    measured = liftoff(e.t, e.measured["pitch"], q)
    if measured is None or measured <= e.t[0]:
        return np.zeros(0)
    mine = liftoff(e.t, predicted, q)
    miss = (mine if mine is not None else e.duration) - measured
    return np.array([math.sqrt(len(e.t)) * weight * miss])


def _statistics(names: list[str], scales: np.ndarray, jac: np.ndarray, res: np.ndarray):
    """Standard errors (naive, effective) and the correlation matrix."""
    m, p = jac.shape
    s2 = float(res @ res) / max(m - p, 1)
    cov_scaled = np.linalg.pinv(jac.T @ jac) * s2
    cov = cov_scaled * np.outer(scales, scales)
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    rho = float(np.corrcoef(res[:-1], res[1:])[0, 1]) if m > 2 and np.std(res) > 0 else 0.0
    rho = min(max(rho, 0.0), 0.999999)
    inflate = math.sqrt((1 + rho) / (1 - rho))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    return dict(zip(names, se)), dict(zip(names, se * inflate)), np.nan_to_num(corr)


def _retry_from_inside(solve: Callable[[np.ndarray], Any], sol: Any, lower: np.ndarray, upper: np.ndarray) -> Any:
    """``sol``, or the solve started again from it with each parameter that
    ended on a bound moved to 1 (its start's magnitude, or its typical
    value, in the solver's units) when that lies inside the bounds: the
    lower cost of the two, its ``nfev`` counting both solves.

    On the shipped recording, OpenBLAS on one thread leaves ``pivot.Dq``
    (which starts at its bound 0) on that bound at a cost of 41.3; on two
    threads the same fit frees it and ends at 27.1. From inside, both end
    at 27.1."""
    stuck = [i for i, side in enumerate(sol.active_mask) if side != 0 and lower[i] < 1.0 < upper[i]]
    if not stuck:
        return sol
    z = sol.x.copy()
    z[stuck] = 1.0
    retry = solve(z)
    best = retry if retry.cost < sol.cost else sol
    best.nfev = sol.nfev + retry.nfev
    return best


def fit_stage(stage: str, free: Sequence[str], plant: PlantParams, sensors: Sensors,
              experiments: Sequence[Experiment], liftoff_weight: float = 1.0) -> tuple[PlantParams, Sensors, StageFit]:
    """Fit one stage's ``free`` parameters (module docstring)."""
    optimize = require("heli.identify", "identify", "scipy.optimize")[0]
    start = time.perf_counter()
    names = list(free)
    held: dict[str, str] = {}
    while True:
        x0 = np.array([get(n, plant, sensors) for n in names])
        scales = np.array([scale_of(n, v) for n, v in zip(names, x0)])
        lower = np.array([bounds_of(n)[0] for n in names]) / scales
        upper = np.array([bounds_of(n)[1] for n in names]) / scales

        def f(z: np.ndarray) -> np.ndarray:
            p, s = with_values(plant, sensors, dict(zip(names, z * scales)))
            return _residuals(stage, p, s, experiments, liftoff_weight)

        z0 = np.clip(x0 / scales, lower, upper)

        def solve(z: np.ndarray) -> Any:
            return optimize.least_squares(f, z, bounds=(lower, upper), diff_step=DIFF_STEP, x_scale=1.0,
                                          max_nfev=MAX_NFEV)

        sol = _retry_from_inside(solve, solve(z0), lower, upper)
        column = np.linalg.norm(sol.jac, axis=0)
        weak = [n for n, c in zip(names, column) if c <= INSENSITIVE * column.max()]
        if not weak:
            break
        on_bound = {n for n, side in zip(names, sol.active_mask) if side != 0}
        for n in weak:
            held[n] = ("the data do not move it where the fit ends, on its bound, even from inside: held at its start"
                       if n in on_bound else "the data do not move it (its sensitivity is nil): held at its start")
        names = [n for n in names if n not in weak]
        if not names:
            raise ConfigError("free", list(free), f"nothing in {list(free)} is identifiable from these "
                              f"experiments in the {stage} stage")
    values = dict(zip(names, sol.x * scales))
    plant, sensors = with_values(plant, sensors, values)
    se, se_eff, corr = _statistics(names, scales, sol.jac, sol.fun)
    combos = [(a, b, float(corr[i, k])) for i, a in enumerate(names) for k, b in enumerate(names)
              if k > i and abs(corr[i, k]) > COLLINEAR]
    return plant, sensors, StageFit(stage, names, values, se, se_eff, corr, held, combos, float(sol.cost),
                                    int(sol.nfev), time.perf_counter() - start, str(sol.message))


def fit_stages(plant: PlantParams, sensors: Sensors, experiments: Sequence[Experiment],
               free: Sequence[str] | None, liftoff_weight: float,
               balance: bool = True) -> tuple[PlantParams, Sensors, list[StageFit]]:
    """Both stages in turn, each on the experiments that carry its channels;
    with ``balance``, the body stage starts from the first experiment's
    statics (:func:`heli.identify.start.balance_start`). With several
    experiments, each stage is fitted to the first alone, then to all from
    there (their contacts with the stops make a rough landscape to start in)."""
    fits = []
    for stage in ("rotor", "body"):
        names = _free_of(stage, free, plant, experiments)
        used = [e for e in experiments if _channels(stage, e)]
        if not names or not used:
            continue
        if stage == "body" and balance and {"Kpp", "pivot.KG", "pivot.bias"} <= set(names):
            plant = balance_start(plant, sensors, used[0])
        if len(used) > 1:  # a continuation: the first experiment alone, then all from there
            plant, sensors, _ = fit_stage(stage, names, plant, sensors, used[:1], liftoff_weight)
        plant, sensors, stage_fit = fit_stage(stage, names, plant, sensors, used, liftoff_weight)
        fits.append(stage_fit)
    return plant, sensors, fits


def _free_of(stage: str, free: Sequence[str] | None, plant: PlantParams,
             experiments: Sequence[Experiment]) -> list[str]:
    if free is not None:
        return [n for n in free if stage_of(n) == stage]
    if stage == "body":
        return list(BODY_DEFAULT)
    drag = "rotor.c2" if plant.rotor.propeller == "quadratic" else "rotor.b"
    names = [*ROTOR_DEFAULT, drag]
    if any(e.speed_unit is None for e in experiments):
        names.append("speed_unit")
    return names


def start_values(fixed: Mapping[str, float], plant: PlantParams, sensors: Sensors) -> tuple[PlantParams, Sensors]:
    """The plant and sensors with the user's ``fixed`` values set."""
    return with_values(plant, sensors, fixed)
