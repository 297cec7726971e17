"""Where a fit starts. The plant starts from the manual (:func:`start_plant`);
before the body stage, the pivot's gravity, the bias and the thrust start
from the experiment's own statics (:func:`balance_start`), because from the
manual's values the body may settle on the wrong stop, where no small
change of a parameter moves it and least squares has no slope to follow."""

from __future__ import annotations

import math

import numpy as np

from ..config import PlantParams
from .experiment import Experiment
from .metrics import step_metrics
from .model import Sensors, predict
from .parameters import with_values

__all__ = ["start_plant", "balance_start", "NOMINAL_TORQUE", "NOMINAL_SPEED", "START_SLEW", "START_AMP_TAU"]

#: The manual's nominal motor torque (N m) at its nominal speed (rad/s):
#: the start of the quadratic drag, c2 = torque / speed^2.
NOMINAL_TORQUE, NOMINAL_SPEED = 0.022, 3050 * 2 * math.pi / 60
#: The start of the amplifier's slew limit, V/s (a fast amplifier: the data
#: bring it down), and its lag, s (short beside the slew).
START_SLEW, START_AMP_TAU = 1000.0, 0.0015


def start_plant() -> PlantParams:
    """Where a fit starts when no plant is given: Quanser's Aero 2 with its
    rotors (``aero2_twin``) and the terms real machines show switched on
    at values from the manual, not from any fit: the stops at ±0.86 rad,
    gravity about level from the manual's mass and centre-of-mass offset
    (``KG = m G l``, in place of Quanser's stiffness Ksp), no bias, no
    quadratic damping, a quadratic propeller whose drag makes the manual's
    nominal torque at its nominal speed, a fast slew-limited amplifier.

    Returns
    -------
    PlantParams
        The start of :func:`heli.identify.fit`.
    """
    p = PlantParams.aero2_twin()
    data = p.to_dict()
    data["Ksp"] = 0.0
    data["pivot"].update(KG=p.m * p.G * p.l, theta0=0.0, bias=0.0, Dq=0.0)
    data["stops"]["enabled"] = True
    data["rotor"].update(propeller="quadratic", c2=NOMINAL_TORQUE / NOMINAL_SPEED**2, slew=START_SLEW,
                         amp_tau=START_AMP_TAU)
    return PlantParams.from_dict(data)


def _equivalent_volts(plant: PlantParams, e: Experiment, sensors: Sensors) -> float:
    """What (1) receives from rotor 0 at the experiment's end: the rotor
    model's thrust in volts, or the held voltage without it."""
    if plant.rotor.model != "motor":
        return float(e.u[-1, 0])
    w = float(predict(plant, e, sensors).speed[-1, 0])
    r = plant.rotor
    if r.propeller == "quadratic":
        return r.thrust_gain * w * abs(w)
    return w * (r.Rm * r.b + r.kt * r.km) / r.kt


def balance_start(plant: PlantParams, sensors: Sensors, e: Experiment) -> PlantParams:
    """``plant`` with ``pivot.KG``, ``pivot.bias`` and ``Kpp`` from the
    statics of an experiment that starts at rest and settles: KG from the
    swing's period (``KG cos(theta_f) = Jp (2 pi / period)^2``), the bias
    from the balance at the starting angle under no thrust, the thrust from
    the balance at the final level ``theta_f``. Unchanged when the
    experiment does not swing or settle."""
    if "pitch" not in e.measured or e.u[-1, 0] == 0:
        return plant
    pitch = e.measured["pitch"]
    m = step_metrics(e.t, {"pitch": pitch}, e.pitch_resolution)
    if m["period"] is None or m["final"] is None:
        return plant
    theta_f, theta_0 = float(m["final"]), float(pitch[0])
    inertia = plant.Jp + plant.m * plant.l**2
    kg = inertia * (2 * math.pi / m["period"]) ** 2 / max(math.cos(theta_f), 0.1)
    bias = -kg * math.sin(theta_0)
    thrust = bias + kg * math.sin(theta_f)
    volts = _equivalent_volts(plant, e, sensors)
    if not (volts > 0 and thrust > 0):
        return plant
    return with_values(plant, sensors, {"pivot.KG": kg, "pivot.bias": bias, "Kpp": thrust / volts})[0]
