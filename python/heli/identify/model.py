"""What a plant predicts an experiment measures: heli's own core runs the
plant (``heli.open_loop``, RK4 with its rotors) under the experiment's
voltages, from rest at the first measured angles, and the measurement model
maps the prediction onto what the sensors report: the speed in the file's
unit (``speed_unit``, rad/s per unit) and the current through the current
sensor's first-order lag (``current_lag``, s; 0 = none)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..config import PlantParams
from ..run.simulate import open_loop
from .experiment import Experiment

__all__ = ["Sensors", "Prediction", "predict", "plant_for", "MAX_STEP"]

#: The longest RK4 step, s: the stops' contact and the current limit are
#: corners that RK4 crosses at first order, so the step stays at 1 ms or
#: below (docs/identification.md, "Numerics").
MAX_STEP = 1e-3


@dataclass(frozen=True)
class Sensors:
    """The measurement model's parameters: ``speed_unit`` (rad/s per unit
    of the speed channel, for the experiments whose files do not document
    it) and ``current_lag`` (s)."""

    speed_unit: float = 1.0
    current_lag: float = 0.0


@dataclass(frozen=True, eq=False)
class Prediction:
    """The predicted channels of an experiment, on its grid (as measured),
    the plant's state ``x`` (n, 4) and the rotors' ``speed`` (n, 2, rad/s)."""

    t: np.ndarray
    channels: dict[str, np.ndarray]
    x: np.ndarray
    speed: np.ndarray


def plant_for(plant: PlantParams, experiment: Experiment) -> PlantParams:
    """The plant in the experiment's configuration (its yaw locked when it was)."""
    return dataclasses.replace(plant, yaw_lock=True) if experiment.yaw_locked else plant


def _lagged(values: np.ndarray, lag: float, dt: float) -> np.ndarray:
    """A first-order lag of time constant ``lag`` on samples ``dt`` apart
    (the discrete pole exp(-dt / lag)), from the first sample's value."""
    if lag <= 0.0:
        return values
    from scipy.signal import lfilter

    a = math.exp(-dt / lag)
    return lfilter([1.0 - a], [1.0, -a], values, zi=[a * values[0]])[0]


def predict(plant: PlantParams, experiment: Experiment, sensors: Sensors = Sensors()) -> Prediction:
    """The plant's prediction of ``experiment`` (module docstring). The RK4
    step is the sample interval divided into at most :data:`MAX_STEP`.

    Parameters
    ----------
    plant : PlantParams
        The plant to simulate.
    experiment : Experiment
        Its inputs and initial angles.
    sensors : Sensors, optional
        The measurement model.

    Returns
    -------
    Prediction
        The predicted channels, on the experiment's samples.
    """
    e = experiment
    k = max(1, math.ceil(e.dt / MAX_STEP - 1e-9))
    u = np.repeat(e.u[:-1], k, axis=0)
    pitch0 = float(e.measured["pitch"][0]) if "pitch" in e.measured else 0.0
    if plant.stops.enabled:  # a body cannot start past its stop (a reading may, by a count)
        pitch0 = min(max(pitch0, plant.stops.lower), plant.stops.upper)
    yaw0 = float(e.measured["yaw"][0]) if "yaw" in e.measured else 0.0
    x, rotor = open_loop(plant_for(plant, e), (pitch0, yaw0, 0.0, 0.0), u, e.dt / k, rotor_outputs=True)
    x, speed, current = x[::k], rotor["speed"][::k], rotor["current"][::k]
    unit = e.speed_unit if e.speed_unit is not None else sensors.speed_unit
    channels = {"pitch": x[:, 0], "yaw": x[:, 1], "speed": speed / unit,
                "current": np.column_stack([_lagged(current[:, j], sensors.current_lag, e.dt) for j in (0, 1)])}
    return Prediction(e.t, {name: channels[name] for name in e.measured}, x, speed)
