"""The ``[simulation]`` section: the run's time grid and integrator, and the
bounds beyond which a run has diverged. Defaults: the core's
(:mod:`.defaults`)."""

from __future__ import annotations

from typing import Literal

from .coerce import Section, State
from .defaults import CORE, section

__all__ = ["Envelope", "Simulation"]


@section("simulation.envelope")
class Envelope(Section):
    """The physical envelope: a run that leaves it has diverged. ``pitch``:
    largest |theta| (rad; the Aero 2 travels about +-0.86 rad between its
    stops); ``yaw_error``: largest |psi - psi_d| (rad); ``rate``: largest
    |theta'|, |psi'| (rad/s)."""

    enabled: bool = CORE
    pitch: float = CORE
    yaw_error: float = CORE
    rate: float = CORE


@section("simulation")
class Simulation(Section):
    """Integration settings (see docs/model.md, "Integration"), the bounds
    beyond which a run has diverged, and the step budget ``max_steps`` on
    t_end / dt."""

    t_end: float = CORE
    dt: float = CORE
    mode: Literal["continuous", "sampled"] = CORE
    sample_rate: float = CORE
    record_dt: float = CORE
    x0: State = CORE
    divergence_limit: float = CORE
    command_limit: float = CORE
    envelope: Envelope = CORE
    max_steps: int = CORE
    corner_events: bool = CORE
    integrator: Literal["rk4", "dp5"] = CORE
    rtol: float = CORE
    atol: float = CORE
