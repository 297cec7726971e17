"""Running scenarios in the Rust core: ``simulate``, ``Simulator``, ``open_loop``."""

from __future__ import annotations

import logging
import time

import numpy as np

from .. import _core
from ..config import PlantParams, Scenario
from .diagnostics import warn_if_fault_never_happens, warn_if_inactive, warn_if_saturated
from ..errors import ConfigError, DivergedError
from .networks import warn_if_inert
from .result import METRIC_NAMES, Result

__all__ = ["simulate", "simulator", "open_loop"]

logger = logging.getLogger(__name__)


def _scenario(scenario: object, what: str) -> Scenario:
    """``scenario`` if it is one, else a TypeError saying what is wanted."""
    if isinstance(scenario, Scenario):
        return scenario
    hint = f" (heli.preset({scenario!r}) gives that preset)" if isinstance(scenario, str) else ""
    raise TypeError(f"{what} needs a heli.Scenario{hint}, got {type(scenario).__name__}")


def simulator(scenario: Scenario) -> _core.Simulator:
    """A stepping simulator for a scenario: ``step()`` hands out the sample at
    the current instant and advances one step (dt, or one sample period),
    never past t_end (after t_end's sample, a HeliError); ``rollout(n)``
    records ``n`` samples (default: all that remain) on the record grid,
    every ``record_dt`` from t = 0 whatever steps came before, never more
    than ``records_remaining``; ``metrics()``. One thread at a time.

    Parameters
    ----------
    scenario : Scenario
        The run to simulate.

    Returns
    -------
    Simulator
        A new :class:`heli.Simulator` (of the Rust core) at t = 0;
        :func:`simulate` is one run to ``t_end`` of such a simulator.

    Raises
    ------
    TypeError
        ``scenario`` is not a :class:`heli.Scenario`.
    """
    return _core.Simulator(_scenario(scenario, "heli.simulator").to_json())


def _metrics(raw: dict) -> dict:
    """The core's metrics; a diverged run's numeric entries become None."""
    if raw["diverged"]:
        raw = {**raw, **{name: None for name in METRIC_NAMES}}
    return raw


def simulate(scenario: Scenario, *, on_divergence: str = "return") -> Result:
    """Run ``scenario`` from t = 0 to ``simulation.t_end``.

    Parameters
    ----------
    scenario : Scenario
        The run: a preset (:func:`heli.preset`), a file
        (:func:`heli.load_scenario`) or either changed with
        :meth:`Scenario.with_`.
    on_divergence : {"return", "raise"}, optional
        What a run that diverges gives (below).

    Returns
    -------
    Result
        The trajectories on the record grid, the metrics and the status.

    Raises
    ------
    DivergedError
        The run diverged and ``on_divergence="raise"``.
    ConfigError
        ``on_divergence`` is neither value.
    TypeError
        ``scenario`` is not a :class:`heli.Scenario` (a preset's name says
        how to make one).

    Notes
    -----
    A run that leaves ``simulation.divergence_limit`` (or produces a
    non-finite value) stops there: with ``on_divergence="return"`` the result
    says ``status == "diverged"`` and holds the trajectory up to then; with
    ``"raise"`` a :class:`heli.DivergedError` is raised instead. An RBF
    network that does nothing in the run gives an
    :class:`heli.errors.InertNetworkWarning` (:mod:`heli.run.networks`); a run
    that ends before the fault, or whose saturation clamps the command most
    of the time, a :class:`heli.errors.SuspiciousSettingWarning`
    (:mod:`heli.run.diagnostics`)."""
    if on_divergence not in ("return", "raise"):
        raise ConfigError("on_divergence", on_divergence,
                          f"on_divergence must be 'return' or 'raise', got {on_divergence!r}")
    scenario = _scenario(scenario, "heli.simulate")
    what = scenario.name or "scenario"
    warn_if_fault_never_happens(scenario, what)
    warn_if_inactive(scenario, what)
    sim = simulator(scenario)
    start = time.perf_counter()
    arrays = sim.rollout()
    result = Result(scenario=scenario, metrics=_metrics(sim.metrics()), **arrays)
    logger.info("simulated %s: %g s of %s in %.3g s wall, %s", what, scenario.simulation.t_end,
                scenario.simulation.mode, time.perf_counter() - start, result.divergence or "ok")
    if result.diverged and on_divergence == "raise":
        raise DivergedError(f"{what} {result.divergence}")
    warn_if_inert(result.metrics, what, scenario)
    warn_if_saturated(scenario, result.u, what, result.diverged)
    return result


def open_loop(plant: PlantParams, x0, u, dt: float, rotor_outputs: bool = False):
    """The plant (1)-(2) alone under voltages applied directly (no dead zone
    or saturation), each held over one RK4 step.

    Parameters
    ----------
    plant : PlantParams
        The plant; the rotors of ``plant.rotor`` (docs/twin.md) start at
        rest and lag the voltages when modelled.
    x0 : array_like, shape (4,)
        The initial state (theta, psi, theta_dot, psi_dot) in rad, rad/s.
    u : array_like, shape (n, 2)
        The voltages (pitch, yaw) in V, row k held over step k.
    dt : float
        The step, s.
    rotor_outputs : bool, optional
        Also return the rotors' speeds and currents.

    Returns
    -------
    x : numpy.ndarray, shape (n + 1, 4)
        The states, ``x[0] = x0``.
    rotor : dict of str to numpy.ndarray
        Only with ``rotor_outputs``: ``rotor["speed"]`` (rad/s) and
        ``rotor["current"]`` (A), each (n + 1, 2), row k under the voltage of
        the step that starts there (the motor model's; the speeds of the
        steady state of what the plant receives, and zero currents, without
        it).

    Raises
    ------
    DivergedError
        A state becomes non-finite.
    ConfigError
        ``u`` or ``x0`` has the wrong shape.
    TypeError
        ``plant`` is not a :class:`heli.PlantParams`.
    """
    if not isinstance(plant, PlantParams):
        raise TypeError(f"open_loop needs a heli.PlantParams, got {type(plant).__name__}")
    u = np.ascontiguousarray(u, dtype=float)
    if u.ndim != 2 or u.shape[1] != 2:
        raise ConfigError("u", u.shape, f"u must have shape (n, 2), got {u.shape}")
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (4,):
        raise ConfigError("x0", x0.tolist(), f"x0 must have 4 entries, got {x0.tolist()}")
    return _core.open_loop(plant.to_json(), tuple(x0), u, float(dt), bool(rotor_outputs))
