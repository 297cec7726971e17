"""Running scenarios in the Rust core: ``simulate``, ``Simulator``, ``open_loop``."""

from __future__ import annotations

import json

import numpy as np

from . import _core
from .config import PlantParams, Scenario
from .errors import ConfigError, DivergedError
from .networks import warn_if_inert
from .result import METRIC_NAMES, Result

__all__ = ["simulate", "simulator", "open_loop"]


def simulator(scenario: Scenario) -> _core.Simulator:
    """A stepping simulator (``step()``, ``rollout(n)``, ``metrics()``) for a scenario."""
    return _core.Simulator(json.dumps(scenario.to_dict()))


def _metrics(raw: dict) -> dict:
    """The core's metrics; a diverged run's numeric entries become None."""
    if raw["diverged"]:
        raw = {**raw, **{name: None for name in METRIC_NAMES}}
    return raw


def simulate(scenario: Scenario, *, on_divergence: str = "return") -> Result:
    """Run ``scenario`` from t = 0 to ``simulation.t_end``.

    A run that leaves ``simulation.divergence_limit`` (or produces a
    non-finite value) stops there: with ``on_divergence="return"`` the result
    says ``status == "diverged"`` and holds the trajectory up to then; with
    ``"raise"`` a :class:`heli.DivergedError` is raised instead. An RBF
    network that does nothing in the run gives an
    :class:`heli.errors.InertNetworkWarning` (:mod:`heli.networks`)."""
    if on_divergence not in ("return", "raise"):
        raise ConfigError("on_divergence", on_divergence,
                          f"on_divergence must be 'return' or 'raise', got {on_divergence!r}")
    sim = simulator(scenario)
    arrays = sim.rollout()
    result = Result(scenario=scenario, metrics=_metrics(sim.metrics()), **arrays)
    if result.diverged and on_divergence == "raise":
        raise DivergedError(f"{scenario.name or 'scenario'} {result.divergence}")
    warn_if_inert(result.metrics, scenario.name or "scenario")
    return result


def open_loop(plant: PlantParams, x0, u, dt: float) -> np.ndarray:
    """The plant (1)-(2) alone under voltages ``u`` (n, 2) applied directly (no
    dead zone or saturation), each held over one RK4 step ``dt``; returns x of
    shape (n + 1, 4) with x[0] = x0."""
    u = np.ascontiguousarray(u, dtype=float)
    if u.ndim != 2 or u.shape[1] != 2:
        raise ConfigError("u", u.shape, f"u must have shape (n, 2), got {u.shape}")
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (4,):
        raise ConfigError("x0", x0.tolist(), f"x0 must have 4 entries, got {x0.tolist()}")
    return _core.open_loop(json.dumps(plant.to_dict()), tuple(x0), u, float(dt))
