"""The sections of what is simulated: the helicopter (1)-(7) and its
rotors (``[plant]``, ``[model]``, ``[plant.rotor]``), and its actuator, the
saturation and the dead zone (8). Defaults: the core's (:mod:`.defaults`)."""

from __future__ import annotations

import json
from typing import Literal

from .. import _core
from .coerce import PerChannel, Section
from .defaults import CORE, section

__all__ = ["Rotor", "Pivot", "Stops", "PlantParams", "DeadZone", "Saturation"]


@section("plant.rotor")
class Rotor(Section):
    """The rotors between the actuator and (1)-(2), ``[plant.rotor]``
    (docs/twin.md; the Rust ``RotorConfig`` is the source of truth). Off by
    default; "lag": a first-order lag of ``tau`` on O(sat(u)); "motor": the
    Aero 2's DC motor (manual: Rm, kt, km, Lm, Jm, i_peak), propeller and
    amplifier lag (fitted to the measured 8 V step: J_prop, b, amp_tau)."""

    model: Literal["off", "lag", "motor"] = CORE
    tau: float = CORE
    Rm: float = CORE
    kt: float = CORE
    km: float = CORE
    Lm: float = CORE
    Jm: float = CORE
    J_prop: float = CORE
    b: float = CORE
    amp_tau: float = CORE
    i_peak: float = CORE
    propeller: Literal["linear", "quadratic"] = CORE
    c2: float = CORE
    thrust_gain: float = CORE
    slew: float = CORE


@section("plant.pivot")
class Pivot(Section):
    """Pitch torques a real pivot shows beyond (1), ``[plant.pivot]``
    (docs/identification.md): gravity about a centre of mass below the
    pivot, a constant bias, quadratic damping. None by default."""

    KG: float = CORE
    theta0: float = CORE
    bias: float = CORE
    Dq: float = CORE


@section("plant.stops")
class Stops(Section):
    """The pitch travel's hard limits, ``[plant.stops]``: a one-sided,
    critically damped spring-damper past each stop. Off by default."""

    enabled: bool = CORE
    lower: float = CORE
    upper: float = CORE
    stiffness: float = CORE
    damping: float = CORE


@section("plant")
class PlantParams(Section):
    """Helicopter parameters of (1)-(7); used for the true plant and the model."""

    m: float = CORE
    G: float = CORE
    l: float = CORE
    Jp: float = CORE
    Jy: float = CORE
    Kpp: float = CORE
    Kpy: float = CORE
    Kyp: float = CORE
    Kyy: float = CORE
    Dpp: float = CORE
    Dyy: float = CORE
    Ksp: float = CORE
    gravity: bool = CORE
    uncertainty: float = CORE
    rotor: Rotor = CORE
    pivot: Pivot = CORE
    stops: Stops = CORE
    yaw_lock: bool = CORE

    @classmethod
    def named(cls, name: str) -> PlantParams:
        """One of the core's named parameter sets (``PlantParams::named``):
        ``"paper"``, ``"aero2"``, ``"aero2_twin"``, ``"aero2_identified"``,
        ``"aero2_identified_twin"``; each is also a class method here.

        Parameters
        ----------
        name : str
            The set's name.

        Returns
        -------
        PlantParams
            A new set; ``scenario.with_({"plant": ...})`` runs it.

        Raises
        ------
        ConfigError
            An unknown name.
        """
        return cls.from_dict(json.loads(_core.plant_params(name)))

    @classmethod
    def paper(cls) -> PlantParams:
        """The paper's simulation set, Section IV (first paragraph): m, Jp, Jy, l
        of the Aero 2, Kpp..Kyy, Dpp, Dyy of the first-generation Aero (docs/errata.md);
        no stiffness, gravity term -m G l cos(theta) as printed in (1).

        Returns
        -------
        PlantParams
            A new set; ``scenario.with_({"plant": ...})`` runs it.
        """
        return cls.named("paper")

    @classmethod
    def aero2(cls) -> PlantParams:
        """Quanser's identified Aero 2 (``aero2_parameters.m``,
        ``aero2_parameters_id.m``, Quanser_Academic_Resources; see
        docs/errata.md): Mb, Dm as l, CAD inertias, identified thrust
        and damping gains and pitch stiffness Ksp, which replaces gravity.

        Returns
        -------
        PlantParams
            A new set; ``scenario.with_({"plant": ...})`` runs it.
        """
        return cls.named("aero2")

    @classmethod
    def aero2_twin(cls) -> PlantParams:
        """:meth:`aero2` with its rotors modelled (``rotor.model = "motor"``,
        docs/twin.md): the virtual Aero 2 that behaves like the machine.

        Returns
        -------
        PlantParams
            A new set; ``scenario.with_({"plant": ...})`` runs it.
        """
        return cls.named("aero2_twin")

    @classmethod
    def aero2_identified(cls) -> PlantParams:
        """A real Aero 2 identified from its own 8 V pitch recording
        (docs/identification.md): pivot gravity, bias, damping and the pitch
        rotor's thrust identified; Jp (CAD) and the stops held; the yaw axis
        Quanser's (it was locked in the recording, so not identified).

        Returns
        -------
        PlantParams
            A new set; ``scenario.with_({"plant": ...})`` runs it.
        """
        return cls.named("aero2_identified")

    @classmethod
    def aero2_identified_twin(cls) -> PlantParams:
        """:meth:`aero2_identified` with its identified rotors (slew-limited
        amplifier, effective resistance, quadratic propeller).

        Returns
        -------
        PlantParams
            A new set; ``scenario.with_({"plant": ...})`` runs it.
        """
        return cls.named("aero2_identified_twin")


@section("dead_zone")
class DeadZone(Section):
    """Asymmetric per-channel dead zone O(u) of (8)."""

    enabled: bool = CORE
    br: PerChannel = CORE
    bl: PerChannel = CORE
    hr: PerChannel = CORE
    hl: PerChannel = CORE


@section("saturation")
class Saturation(Section):
    """Voltage clamp applied before the dead zone (Section V: +-24 V)."""

    enabled: bool = CORE
    limit: PerChannel = CORE
