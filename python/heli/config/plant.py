"""The sections of what is simulated: the helicopter (1)-(7) and its
rotors (``[plant]``, ``[model]``, ``[plant.rotor]``), and its actuator, the
saturation and the dead zone (8). Defaults: the core's (:mod:`.defaults`)."""

from __future__ import annotations

import dataclasses
from typing import Literal

from .coerce import PerChannel, Section
from .defaults import CORE, section

__all__ = ["Rotor", "PlantParams", "DeadZone", "Saturation"]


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

    @classmethod
    def paper(cls) -> PlantParams:
        """The paper's simulation set, Section IV (first paragraph): m, Jp, Jy, l
        of the Aero 2, Kpp..Kyy, Dpp, Dyy of the first-generation Aero (docs/errata.md);
        no stiffness, gravity term -m G l cos(theta) as printed in (1)."""
        return cls()

    @classmethod
    def aero2(cls) -> PlantParams:
        """Quanser's identified Aero 2 (``aero2_parameters.m``,
        ``aero2_parameters_id.m``, Quanser_Academic_Resources; see
        docs/errata.md): Mb, Dm as l, CAD inertias, identified thrust
        and damping gains and pitch stiffness Ksp, which replaces gravity."""
        return cls(m=1.07, G=9.81, l=0.0024, Jp=0.0232, Jy=0.0238, Kpp=0.00321,
                   Kpy=0.00137, Kyp=-0.00319, Kyy=0.00610, Dpp=0.00199,
                   Dyy=0.00192, Ksp=0.00744, gravity=False)

    @classmethod
    def aero2_twin(cls) -> PlantParams:
        """:meth:`aero2` with its rotors modelled (``rotor.model = "motor"``,
        docs/twin.md): the virtual Aero 2 that behaves like the machine."""
        return dataclasses.replace(cls.aero2(), rotor=Rotor(model="motor"))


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
