"""heli: neuro-adaptive fault-tolerant control of the 2-DOF helicopter
(Quanser Aero 2) with a sensor gain fault and an unknown dead zone.

The numerics run in the Rust core (``heli._core``); this package holds the
configuration, presets, results and command line. matplotlib and hardware
libraries are imported only when used.

Three names are about controllers and are different things:
:class:`heli.ControllerConfig` is the ``[controller]`` section of a
:class:`heli.Scenario` (its gains and laws, a frozen dataclass);
:func:`heli.controller` makes, from a whole scenario, a
:class:`heli.Controller`, the observer and controller of a real-time loop
(stepped one sample at a time, in the Rust core). Likewise
:func:`heli.simulator` makes a :class:`heli.Simulator`, the stepping
simulation of a scenario, which :func:`heli.simulate` runs to the end."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._core import SUPPORTED_NODES, Controller, Simulator, __version__, build_info
from .config import (
    Baseline,
    ControllerConfig,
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

if TYPE_CHECKING:  # at run time, loaded on first use (__getattr__)
    from .realtime.log import load_log
    from .sweep import sweep as run_sweep

__all__ = [
    "__version__",
    "build_info",
    "SUPPORTED_NODES",
    # configuration
    "Scenario", "PlantParams", "DeadZone", "Saturation", "Fault", "Network", "Rbf",
    "Observer", "ControllerConfig", "Estimator", "Baseline", "Sensor", "Reference", "Envelope", "Simulation",
    "load_scenario", "preset", "presets", "measured",
    # running
    "simulate", "simulator", "Simulator", "open_loop", "to_control", "Result", "load_result",
    "Controller", "controller", "load_log", "run_sweep", "sweep",
    # errors
    "HeliError", "ConfigError", "FileError", "DivergedError", "HardwareError", "MissingDependencyError",
    # warnings
    "HeliWarning", "InertNetworkWarning", "SuspiciousSettingWarning",
]


def controller(scenario: Scenario) -> Controller:
    """The scenario's observer and controller for a real-time loop:
    ``step(t, y_measured, truth=None) -> (u1, u2)``.

    Parameters
    ----------
    scenario : Scenario
        The whole run description; its ``[controller]`` section
        (:class:`heli.ControllerConfig`) picks the law, the other sections
        its observer, networks, reference and fault.

    Returns
    -------
    Controller
        A new :class:`heli.Controller` (of the Rust core) at t = 0; each
        ``step`` advances it over the time elapsed since the previous one.
    """
    return Controller(scenario.to_json())


def __getattr__(name: str):
    """``heli.load_log``, ``heli.run_sweep`` and ``heli.sweep`` load their
    subpackages on first use, so that ``import heli`` stays light.
    ``heli.run_sweep`` is the function :func:`heli.sweep.sweep`;
    ``heli.sweep`` is the subpackage (calling it is deprecated)."""
    if name == "load_log":
        from .realtime.log import load_log

        return load_log
    if name == "run_sweep":
        from .sweep import sweep

        return sweep
    if name == "sweep":
        from importlib import import_module

        return import_module(".sweep", __name__)
    raise AttributeError(f"module 'heli' has no attribute {name!r}")
