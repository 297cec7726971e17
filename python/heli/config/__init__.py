"""Configuration: a scenario is a tree of frozen dataclasses (sections)
mirroring ``docs/scenario.md``, with the core's defaults
(:mod:`heli.config.defaults`), read from and written to TOML; the paper's
cases as presets (:mod:`heli.config.presets`) and their measured-signal form
(:mod:`heli.config.measured_form`)."""

from typing import TYPE_CHECKING

from .control import Baseline, ControllerConfig, Estimator, Excitation, Network, Observer, Rbf
from .lag_aware import FaultEstimator, Ftc, Ftlqr
from .plant import DeadZone, Pivot, PlantParams, Rotor, Saturation, Stops
from .scenario import Scenario, load_scenario
from .signals import Disturbance, Fault, Reference, Sensor
from .simulation import Envelope, Simulation

__all__ = [
    "PlantParams", "Rotor", "Pivot", "Stops", "DeadZone", "Saturation", "Fault", "Network", "Rbf",
    "Observer", "ControllerConfig", "Estimator", "Baseline", "Excitation", "Ftc", "FaultEstimator", "Ftlqr",
    "Sensor", "Disturbance", "Reference", "Envelope",
    "Simulation", "Scenario", "load_scenario",
]


if not TYPE_CHECKING:  # a type checker reports the former name as missing: it is deprecated
    def __getattr__(name: str):
        """``heli.config.Controller``, the former name of :class:`ControllerConfig`
        (a DeprecationWarning: :func:`heli.controller` makes a controller, this
        is the ``[controller]`` section of a scenario)."""
        if name == "Controller":
            from .._deprecation import renamed

            renamed("heli.config.Controller", "heli.config.ControllerConfig (heli.ControllerConfig)")
            return ControllerConfig
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
