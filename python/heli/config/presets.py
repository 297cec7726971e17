"""The paper's cases as scenarios: a Section IV base, a Section V base derived
from it, and small per-case overrides. Built on demand by :func:`preset`.
Every case also exists in measured-signal form, ``<name>_measured``
(:func:`heli.measured`); the Section V controller cases also with the fan's
wind, ``exp_*_wind`` (docs/wind.md)."""

from __future__ import annotations

import math
import os
from functools import cache
from pathlib import Path
from typing import Any

from .experiments import EXPERIMENTS, IDENT
from .plant import PlantParams
from .scenario import Scenario
from .signals import Disturbance
from .suggestions import did_you_mean
from ..errors import ConfigError
from .measured_form import measured

__all__ = ["presets", "preset", "scenario_of", "PRESET_PREFIX", "TWIN"]


def _at(section: str, **values: Any) -> dict[str, Any]:
    """Dotted overrides ``{"section.key": value}`` for one section."""
    return {f"{section}.{k}": v for k, v in values.items()}


def _r(r1: float, r2: float) -> dict[str, Any]:
    """The fault-law gains of (33) that Cases 1, 2, 4 and 5 vary."""
    return _at("observer", r1=r1, r2=r2)


# Section IV, simulation, is the core's default scenario (the Rust `Default`s
# are the paper's Section IV set and its open choices' defaults,
# docs/scenario.md), so it overrides nothing; tests/reference_impl.py holds
# the paper's printed values independently, and test_reference_impl checks
# case_b_proposed against them. Cases A.1-A.3 state no controller: they use
# Case B's.
_SECTION_IV: dict[str, Any] = {}

# Section V, the experiment, reproduced in simulation; applied on Section IV.
# Only what differs from it: the paper's Section V also prints P21 = P22 = 1,
# Lambda1 = Lambda2 = 15 and epsilon = 0.25, Section IV's values, and its
# model is Section IV's plant.
_SECTION_V: dict[str, Any] = {
    "plant": PlantParams.aero2(),
    "saturation.enabled": True,
    "fault.lam": 0.7,
    # 55 centres on the diagonal of the Section IV grids' box: the inputs lie
    # off that line (rates are 90 degrees out of phase with the angles), so
    # the widths are about twice the grids' (docs/networks.md).
    "rbf.nodes": 55, "rbf.observer.layout": "diagonal",
    "rbf.controller.layout": "diagonal", "rbf.observer.width": 0.8, "rbf.controller.width": 1.4,
    **_at("observer", P11=450.0, P12=450.0, lambda1=0.8, lambda2=0.8, r1=0.15, r2=1e-4),
    **_at("controller", c1=18.0, c2=19.0, lambda3=0.015, sigma3=0.01, lambda4=10.0, sigma4=0.6),
}
#: The comparison controller's own gains of Section V (65)-(67), on its presets only (the
#: proposed controller would ignore them: a setting that does nothing warns).
_COMPARISON_V: dict[str, Any] = _at("controller", kind="comparison", lambda5=10.0, sigma5=0.6)

#: The twin (docs/twin.md): the Section V settings on a virtual Aero 2 with its
#: rotors modelled, sampled at 500 Hz (heli run's default rate), the Aero 2's
#: encoders, white sensor noise of 0.1 mrad per sample; applied on Section V.
TWIN: dict[str, Any] = {
    "plant": PlantParams.aero2_twin(), "simulation.mode": "sampled",
    "simulation.sample_rate": 500.0, "simulation.record_dt": 2e-3,
    "sensor.resolution": (2 * math.pi / 2880, 2 * math.pi / 4096),
    "sensor.noise": 1e-4, "sensor.seed": 7,
}


def _twin_gains(c1: float, c2: float, p: float) -> dict[str, Any]:
    """c1, c2 and the Section V observer's P scaled by p (heli reproduce's
    twin_gains sweep): P11 = P12 = 450 p, and P21 = P22 = p (Section V's 1)."""
    return {"controller.c1": c1, "controller.c2": c2,
            **_at("observer", P11=450.0 * p, P12=450.0 * p, P21=p, P22=p)}


# The lag-aware controllers (docs/ftc-machine.md) on the twin: its settings,
# the controller's model the twin's own parameter set with its rotor
# constants (the designs need them); applied on the twin. On the identified
# twin of a real Aero 2 (docs/identification.md) with its yaw free and its
# stops on: the model is the identified set, smooth (the stops are the
# plant's).
_IDENTIFIED = PlantParams.aero2_identified_twin()
_MACHINE: dict[str, Any] = {"model": PlantParams.aero2_twin(), "controller.kind": "ftc"}
_MACHINE_IDENTIFIED: dict[str, Any] = {
    "plant": _IDENTIFIED, "controller.kind": "ftc",
    "model": _IDENTIFIED.to_dict() | {"stops": _IDENTIFIED.stops.to_dict() | {"enabled": False}},
}
#: heli.design.ftlqr's design for the identified model at 500 Hz (tests/test_ftc.py
#: re-designs it); the twin's is the core's default [ftlqr].
_FTLQR_IDENTIFIED: dict[str, Any] = {
    "ftlqr.k": ((44.09714438, -13.13186684, 18.29458727, -4.965631715, 0.6, -0.01915320628,
                 0.02346511626, -0.000232250278),
                (16.29584806, 47.82087178, 7.868892799, 20.56635031, -0.01611012462, 0.4991082414,
                 -0.0002679431105, 0.01719711773)),
    "ftlqr.ki": ((51.01193452, -14.05587205), (17.85173249, 46.58900331)),
    "ftlqr.kalman": ((0.05840305601, -7.689302303e-06, 7.464408616e-09, 1.365924561e-09),
                     (-3.897083167e-06, 0.05846423041, -3.095973233e-09, 5.927876717e-09),
                     (0.8785715946, -0.0002348954779, 7.720860639e-06, 1.412987412e-06),
                     (-0.0001191634279, 0.8804357652, -3.202538904e-06, 6.132669448e-06),
                     (1.147276893e-05, -9.388955916e-06, 0.9877992823, 4.247173538e-14),
                     (2.099421089e-06, 1.797708474e-05, 4.247173538e-14, 0.9877995557),
                     (-1.340576934e-17, -2.605804691e-16, 6.975560103e-16, 1.72956072e-20),
                     (1.288757692e-16, 5.172885567e-16, 1.824994842e-21, 5.047196673e-16),
                     (6.674884142, 2.890326625e-05, -5.355951687e-08, -9.80087827e-09),
                     (1.297773992e-05, 6.674667311, 2.221540102e-08, -4.253618533e-08)),
}
#: The LQ servo: no change detector (it hurts it, docs/ftc-machine.md).
_FTLQR: dict[str, Any] = {"controller.kind": "ftlqr", "ftc.estimator.detect": False}

_TWIN_NOTE = (" Gains: the least-cost stable setting of heli reproduce's twin_gains sweep on the "
              "twin (docs/twin.md); they keep the loop stable but do not track within 10 % of the "
              "amplitude: a starting point for a hardware run, not a result.")
# Section V with the fan: the gusts of docs/wind.md at their defaults, the same
# realisation (seed) for every controller; applied on Section V.
_WIND: dict[str, Any] = {"disturbance.kind": "gusts"}

_NOTE = {
    "IV": "Section IV simulation parameters.",
    "twin": ("Section V settings on the twin (PlantParams.aero2_twin: Quanser's Aero 2 with its "
             "rotors' measured lag, docs/twin.md), sampled at 500 Hz, Aero 2 encoders, 0.1 mrad "
             "sensor noise."),
    "V": ("Section V experiment, simulated: plant = Quanser's identified Aero 2 "
          "(PlantParams.aero2), model = the Section IV set the paper says it "
          "used, 55 diagonal RBF nodes, 24 V saturation, lambda = 0.7; no "
          "wind (the fan's wind: the presets exp_*_wind, docs/wind.md)."),
    "machine": ("On the twin (PlantParams.aero2_twin, docs/twin.md) with the twin's settings (500 Hz, "
                "Aero 2 encoders, 0.1 mrad noise, +-24 V, 2 A, lambda = 0.7 at Tf = 10 s); the "
                "controller's model is the twin's parameter set with its rotor constants "
                "(docs/ftc-machine.md)."),
    "machine_identified": ("On the identified twin of a real Aero 2 (PlantParams.aero2_identified_twin, "
                           "docs/identification.md: quadratic propeller, pivot gravity, bias and "
                           "damping), yaw free, stops on, with the twin's settings; the controller's "
                           "model is the identified set without the stops (docs/ftc-machine.md)."),
    "ident": ("Identification experiment (docs/identification.md) on the identified twin of a real "
              "Aero 2 (PlantParams.aero2_identified_twin) in its recorded configuration: yaw locked, at "
              "rest on its lower stop, sampled at 500 Hz, Aero 2 encoders, 0.1 mrad noise."),
    "V+wind": ("Section V experiment, simulated, as the exp_* preset without _wind, with "
               f"the fan's wind: gusts of {Disturbance().amplitude[0]:g} N m RMS per channel, "
               f"{Disturbance().bandwidth:g} Hz bandwidth, seed {Disturbance().seed} (docs/wind.md)."),
}
_CASE_A = "Case A, observer accuracy; Case B controller gains (the paper gives none for Case A)."
_ERRATUM_45 = " The paper's 'Cases 1 and 2' in Section V read 'Cases 4 and 5'."

# name -> (section, description, overrides)
_PRESETS: dict[str, tuple[str, str, dict[str, Any]]] = {
    "case_1_1": ("IV", f"Case 1.1 (Fig. 3), r1 = 0.8, r2 = 0.001: {_CASE_A}", _r(0.8, 0.001)),
    "case_1_2": ("IV", f"Case 1.2 (Fig. 3), r1 = 0.8, r2 = 0.01: {_CASE_A}", _r(0.8, 0.01)),
    "case_1_3": ("IV", f"Case 1.3 (Fig. 3), r1 = 0.8, r2 = 0.1: {_CASE_A}", _r(0.8, 0.1)),
    "case_2_1": ("IV", f"Case 2.1 (Fig. 4), r1 = 0.08, r2 = 0.01: {_CASE_A}", _r(0.08, 0.01)),
    "case_2_2": ("IV", f"Case 2.2 (Fig. 4), r1 = 0.8, r2 = 0.01: {_CASE_A}", _r(0.8, 0.01)),
    "case_2_3": ("IV", f"Case 2.3 (Fig. 4), r1 = 1.8, r2 = 0.01: {_CASE_A}", _r(1.8, 0.01)),
    "case_3_1": ("IV", f"Case 3.1 (Fig. 5), fault at Tf = 10 s: {_CASE_A}", {"fault.Tf": 10.0}),
    "case_3_2": ("IV", f"Case 3.2 (Fig. 5), fault at Tf = 15 s: {_CASE_A}", {"fault.Tf": 15.0}),
    "case_b_proposed": ("IV", "Case B (Fig. 6): the proposed controller (43)-(57).", {}),
    "case_b_comparison": ("IV", "Case B (Fig. 6): the adaptive dead-zone compensation "
                          "controller of [40], (65)-(67).", {"controller.kind": "comparison"}),
    "case_c_proposed": ("IV", "Case C (Fig. 7): the proposed controller, with fault "
                        "compensation.", {}),
    "case_c_no_compensation": ("IV", "Case C (Fig. 7): the proposed controller without "
                               "fault compensation (h_hat held at 1).",
                               {"controller.kind": "no_fault_compensation"}),
    "case_4_1": ("V", "Case 4.1 (Fig. 9), r1 = 0.15, r2 = 1e-5: observer accuracy."
                 + _ERRATUM_45, _r(0.15, 1e-5)),
    "case_4_2": ("V", "Case 4.2 (Fig. 9), r1 = 0.15, r2 = 1e-4: observer accuracy. "
                 "Erratum: the paper prints r2 = 0.001 for both Cases 4.2 and 4.3; "
                 "the middle value is 1e-4, which it later calls optimal."
                 + _ERRATUM_45, _r(0.15, 1e-4)),
    "case_4_3": ("V", "Case 4.3 (Fig. 9), r1 = 0.15, r2 = 1e-3: observer accuracy."
                 + _ERRATUM_45, _r(0.15, 1e-3)),
    "case_5_1": ("V", "Case 5.1 (Fig. 10), r1 = 0.05, r2 = 1e-5: observer accuracy."
                 + _ERRATUM_45, _r(0.05, 1e-5)),
    "case_5_2": ("V", "Case 5.2 (Fig. 10), r1 = 0.15, r2 = 1e-5: observer accuracy."
                 + _ERRATUM_45, _r(0.15, 1e-5)),
    "case_5_3": ("V", "Case 5.3 (Fig. 10), r1 = 0.25, r2 = 1e-4 as printed (r2 is "
                 "not held constant across Case 5): observer accuracy."
                 + _ERRATUM_45, _r(0.25, 1e-4)),
    "case_6_1": ("V", "Case 6.1 (Fig. 11), fault at Tf = 10 s: observer accuracy.",
                 {"fault.Tf": 10.0}),
    "case_6_2": ("V", "Case 6.2 (Fig. 11), fault at Tf = 15 s: observer accuracy.",
                 {"fault.Tf": 15.0}),
    "exp_b_proposed": ("V", "Experiment (Fig. 12): the proposed controller.", {}),
    "exp_b_comparison": ("V", "Experiment (Fig. 12): the adaptive dead-zone compensation "
                         "controller of [40], (65)-(67).", _COMPARISON_V),
    "exp_c_proposed": ("V", "Experiment (Fig. 13): the proposed controller, with fault "
                       "compensation.", {}),
    "exp_c_no_compensation": ("V", "Experiment (Fig. 13): the proposed controller without "
                              "fault compensation (h_hat held at 1).",
                              {"controller.kind": "no_fault_compensation"}),
    "exp_b_proposed_twin": ("twin", "Experiment (Fig. 12) on the twin: the proposed controller."
                            + _TWIN_NOTE, _twin_gains(1.0, 0.5, 1.0)),
    "exp_b_comparison_twin": ("twin", "Experiment (Fig. 12) on the twin: the comparison "
                              "controller of [40]." + _TWIN_NOTE,
                              {**_COMPARISON_V, **_twin_gains(1.0, 0.1, 0.3)}),
    "exp_c_proposed_twin": ("twin", "Experiment (Fig. 13) on the twin: the proposed controller, "
                            "with fault compensation." + _TWIN_NOTE, _twin_gains(1.0, 0.5, 1.0)),
    "exp_c_no_compensation_twin": ("twin", "Experiment (Fig. 13) on the twin: the proposed "
                                   "controller without fault compensation." + _TWIN_NOTE,
                                   {"controller.kind": "no_fault_compensation",
                                    **_twin_gains(0.5, 0.1, 1.0)}),
    **{f"{case}_{kind}": (section, f"{what} settings with the {label} baseline instead of the "
                          "paper's controllers (gains of heli.design.baseline_gains, docs/baselines.md).",
                          {"controller.kind": kind})
       for case, section, what in (("case_b", "IV", "Case B (Fig. 6)"), ("case_c", "IV", "Case C (Fig. 7)"),
                                   ("exp_b", "V", "Experiment (Fig. 12)"),
                                   ("exp_c", "V", "Experiment (Fig. 13)"))
       for kind, label in (("lqr", "LQR (state feedback with integral action)"),
                           ("pid", "decoupled PID"))},
}
#: The Section V controller cases (the paper's and the baselines) with the
#: fan's wind: ``exp_*_wind``.
_PRESETS.update({f"{name}_wind": ("V+wind", description, overrides)
                 for name, (section, description, overrides) in list(_PRESETS.items())
                 if section == "V" and name.startswith("exp_")})


_PRESETS.update({name: ("ident", description, overrides) for name, (description, overrides)
                 in EXPERIMENTS.items()})

#: The lag-aware controllers (docs/ftc-machine.md), on the twin and on the identified twin.
_PRESETS.update({
    "exp_b_ftc_twin": ("machine", "Experiment (Fig. 12) settings with the lag-aware backstepping "
                       "controller (controller.kind = \"ftc\": the rotor thrust as a third step, an "
                       "extended-state observer, the fault estimated on the measured thrust).",
                       {"controller.kind": "ftc"}),
    "exp_b_ftlqr_twin": ("machine", "Experiment (Fig. 12) settings with the fault-tolerant LQ servo "
                         "(controller.kind = \"ftlqr\": plant + rotor + amplifier, Kalman filter, the "
                         "same fault estimate; gains of heli.design.ftlqr).", _FTLQR),
    "exp_b_ftc_identified": ("machine_identified", "The lag-aware backstepping controller on the "
                             "identified twin.", {"controller.kind": "ftc"}),
    "exp_b_ftlqr_identified": ("machine_identified", "The fault-tolerant LQ servo on the identified "
                               "twin (gains of heli.design.ftlqr for its model).",
                               {**_FTLQR, **_FTLQR_IDENTIFIED}),
})


@cache
def _base(section: str) -> Scenario:
    """The validated Section IV or Section V base scenario (with the wind: "V+wind")."""
    if section == "IV":
        return Scenario().with_(_SECTION_IV)
    if section == "twin":
        return _base("V").with_(TWIN)
    if section == "V+wind":
        return _base("V").with_(_WIND)
    if section == "ident":
        return _base("IV").with_(IDENT)
    if section == "machine":
        return _base("twin").with_(_MACHINE)
    if section == "machine_identified":
        return _base("twin").with_(_MACHINE_IDENTIFIED)
    return _base("IV").with_(_SECTION_V)


_MEASURED = "_measured"
#: Sections whose presets read measured signals only, so have no measured form.
_MEASURED_ONLY = ("ident", "machine", "machine_identified")


def presets() -> list[str]:
    """Names of every preset: the paper's cases in its order, then each in
    measured-signal form.

    Returns
    -------
    list of str
        The names (a measured form ends in ``_measured``); :func:`preset`
        takes any of them, ``heli scenarios`` lists them.
    """
    return list(_PRESETS) + [name + _MEASURED for name, (section, _, _) in _PRESETS.items()
                             if section not in _MEASURED_ONLY]


def preset(name: str) -> Scenario:
    """The scenario of one paper case (see :func:`presets` for the names).

    Parameters
    ----------
    name : str
        One of :func:`presets` (``"case_b_proposed"``, ``"exp_b_proposed"``,
        ``"case_b_proposed_measured"``, ...; ``heli scenarios`` lists them).

    Returns
    -------
    Scenario
        A new scenario, named ``name``, its description saying what it
        reproduces.

    Raises
    ------
    ConfigError
        An unknown name (with the nearest names).
    TypeError
        ``name`` is not a str.
    """
    if not isinstance(name, str):
        raise TypeError(f"heli.preset needs a preset name (a str; heli.presets() lists them), "
                        f"got {type(name).__name__}")
    if name.endswith(_MEASURED) and name.removesuffix(_MEASURED) in _PRESETS \
            and _PRESETS[name.removesuffix(_MEASURED)][0] not in _MEASURED_ONLY:
        return measured(preset(name.removesuffix(_MEASURED)))
    if name not in _PRESETS:
        raise ConfigError("preset", name, f"unknown preset {name!r}" + (did_you_mean(name, presets()) or
                          f"; heli.presets() (or `heli scenarios`) lists the {len(presets())}"))
    section, description, overrides = _PRESETS[name]
    return _base(section).with_(
        {**overrides, "name": name, "description": f"{description} {_NOTE[section]}"})


#: Names a preset explicitly where a file of the same name exists (``preset:NAME``).
PRESET_PREFIX = "preset:"


def scenario_of(spec: str, root: str | os.PathLike = ".") -> Scenario:
    """The scenario ``spec`` names on a command line or in a sweep spec.

    Parameters
    ----------
    spec : str
        A preset name (``preset:NAME`` says so explicitly) or a scenario file.
    root : str or os.PathLike, optional
        The directory a relative file name is relative to.

    Returns
    -------
    Scenario
        The preset, or the file's scenario.

    Raises
    ------
    ConfigError
        ``spec`` is neither, or both a preset and a file (the message says
        how to choose: ``./NAME`` for the file), never a guess.
    FileError
        The file cannot be read as a scenario.
    """
    from .scenario import load_scenario

    if spec.startswith(PRESET_PREFIX):
        return preset(spec[len(PRESET_PREFIX):])
    path = Path(spec) if Path(spec).is_absolute() else Path(root) / spec
    is_file = os.path.lexists(path)
    if spec in presets():
        if is_file and spec == os.path.basename(spec):
            raise ConfigError("scenario", spec, f"{spec!r} is both a preset and the file {str(path)!r}: "
                              f"write ./{spec} for the file, or {PRESET_PREFIX}{spec} for the preset")
        return preset(spec)
    if is_file:
        return load_scenario(path)
    raise ConfigError("scenario", spec, f"{spec!r} is neither a preset (see `heli scenarios`) nor a file")
