"""heli: neuro-adaptive fault-tolerant control of the 2-DOF helicopter
(Quanser Aero 2) with a sensor gain fault and an unknown dead zone.

The numerics run in the Rust core (``heli._core``); this package holds the
configuration, presets, results and command line. matplotlib and hardware
libraries are imported only when used."""

from __future__ import annotations

from ._core import SUPPORTED_NODES, Controller, __version__, build_info
from .config import (
    Baseline,
    Controller as ControllerConfig,
    DeadZone,
    Envelope,
    Estimator,
    Fault,
    Network,
    Observer,
    PlantParams,
    Rbf,
    Reference,
    Saturation,
    Scenario,
    Sensor,
    Simulation,
    load_scenario,
)
from .errors import (
    ConfigError, DivergedError, FileError, HardwareError, HeliError, HeliWarning, InertNetworkWarning,
    MissingDependencyError, SuspiciousSettingWarning,
)
from .design.control_system import to_control
from .config.measured_form import measured
from .config.presets import preset, presets
from .run.result import Result, load_result
from .run.simulate import open_loop, simulate, simulator

__all__ = [
    "__version__",
    "build_info",
    "SUPPORTED_NODES",
    # configuration
    "Scenario", "PlantParams", "DeadZone", "Saturation", "Fault", "Network", "Rbf",
    "Observer", "ControllerConfig", "Estimator", "Baseline", "Sensor", "Reference", "Envelope", "Simulation",
    "load_scenario", "preset", "presets", "measured",
    # running
    "simulate", "simulator", "open_loop", "to_control", "Result", "load_result",
    "Controller", "controller", "load_log", "sweep",
    # errors
    "HeliError", "ConfigError", "FileError", "DivergedError", "HardwareError", "MissingDependencyError",
    # warnings
    "HeliWarning", "InertNetworkWarning", "SuspiciousSettingWarning",
]


def controller(scenario: Scenario) -> Controller:
    """The scenario's observer and controller for a real-time loop:
    ``step(t, y_measured, truth=None) -> (u1, u2)``."""
    return Controller(scenario.to_json())


def __getattr__(name: str):
    """``heli.load_log`` and ``heli.sweep`` load their subpackages on first use,
    so that ``import heli`` stays light. ``heli.sweep`` is the subpackage,
    callable as its ``sweep`` function: ``heli.sweep(base, vary, n=...)``."""
    if name == "load_log":
        from .realtime.log import load_log

        return load_log
    if name == "sweep":
        from importlib import import_module

        return import_module(".sweep", __name__)
    raise AttributeError(f"module 'heli' has no attribute {name!r}")
