"""The parameters an identification can free: dotted paths into the plant
(``"Kpp"``, ``"rotor.Rm"``, ``"pivot.KG"``) and the measurement model's
``speed_unit`` and ``current_lag``; which stage fits each (the rotors'
from speed and current first, then the body's from the angles); their
bounds and the scale of a step in each."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

from ..config import PlantParams
from ..config.suggestions import did_you_mean
from ..errors import ConfigError
from .model import Sensors

__all__ = ["SENSOR_PARAMETERS", "ROTOR_DEFAULT", "BODY_DEFAULT", "stage_of", "get", "with_values",
           "bounds_of", "scale_of", "check_names"]

#: The measurement model's parameters (:class:`heli.identify.model.Sensors`).
SENSOR_PARAMETERS = ("speed_unit", "current_lag")
#: What the rotor stage frees by default (the propeller's drag per its law:
#: ``rotor.c2`` quadratic, ``rotor.b`` linear; ``speed_unit`` when the file
#: does not document it). Held: kt, km (the manual's; with them free the
#: armature equation is singular), Jm, Lm, i_peak, amp_tau.
ROTOR_DEFAULT = ("rotor.Rm", "rotor.J_prop", "rotor.slew", "current_lag")
#: What the body stage frees by default. Held: Jp (the angles identify
#: torques over Jp, not Jp), the stops, theta0.
BODY_DEFAULT = ("Kpp", "Dpp", "pivot.KG", "pivot.bias", "pivot.Dq")
#: Parameters that may take either sign; every other one is >= 0.
SIGNED = {"pivot.bias", "pivot.theta0", "Kpy", "Kyp", "stops.lower", "stops.upper"}
#: The scale of a step in a parameter that starts at 0.
TYPICAL = {"pivot.bias": 0.01, "pivot.Dq": 0.01, "pivot.theta0": 0.1, "pivot.KG": 0.01, "current_lag": 0.005,
           "rotor.slew": 300.0, "Dpp": 1e-3, "Ksp": 1e-3}


def stage_of(name: str) -> str:
    """"rotor" for the rotors' and the sensors' parameters, "body" for the rest."""
    return "rotor" if name.startswith("rotor.") or name in SENSOR_PARAMETERS else "body"


def _leaves(plant: PlantParams) -> list[str]:
    out = []
    for key, value in plant.to_dict().items():
        if isinstance(value, dict):
            out += [f"{key}.{k}" for k, v in value.items() if isinstance(v, (int, float)) and not isinstance(v, bool)]
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            out.append(key)
    return out


def check_names(names: Sequence[str], plant: PlantParams) -> None:
    """ConfigError for a name that is neither a numeric plant key nor a sensor parameter."""
    known = _leaves(plant) + list(SENSOR_PARAMETERS)
    for name in names:
        if name not in known:
            raise ConfigError("free", name, f"free parameter {name!r} is not a numeric plant key nor one of "
                              f"{list(SENSOR_PARAMETERS)}" + did_you_mean(name, known))


def get(name: str, plant: PlantParams, sensors: Sensors) -> float:
    if name in SENSOR_PARAMETERS:
        return float(getattr(sensors, name))
    node: Any = plant
    for key in name.split("."):
        node = getattr(node, key)
    return float(node)


def with_values(plant: PlantParams, sensors: Sensors, values: Mapping[str, float]) -> tuple[PlantParams, Sensors]:
    """The plant and sensors with ``values`` set (validated by the core on use)."""
    sensor_values = {k: v for k, v in values.items() if k in SENSOR_PARAMETERS}
    plant_values = {k: v for k, v in values.items() if k not in SENSOR_PARAMETERS}
    data = plant.to_dict()
    for path, value in plant_values.items():
        *parents, leaf = path.split(".")
        node = data
        for key in parents:
            node = node[key]
        node[leaf] = float(value)
    return PlantParams.from_dict(data), dataclasses.replace(sensors, **sensor_values)


def bounds_of(name: str) -> tuple[float, float]:
    return (-float("inf"), float("inf")) if name in SIGNED else (0.0, float("inf"))


def scale_of(name: str, start: float) -> float:
    return abs(start) if start != 0.0 else TYPICAL.get(name, 1e-3)
