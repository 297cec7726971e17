"""The run sets that compare the measured-signal form with the oracle one
(docs/measured-signals.md): the same cases under sensors and failures, the
measured form alone under model errors and design options, and the lambda x
Tf sweep on one case; :data:`PAIRS` says which oracle set each measured set
stands beside. Kinds "signals" and "sweep": not part of the claims audit."""

from __future__ import annotations

import math

from ...config import Observer, PlantParams
from .cases import EXPERIMENT_CASES
from .plan import SHORT_AFTER_TF, Plan, Variant, at_horizon, scenario_for

__all__ = ["SIGNAL_CASES", "signal_variants", "SWEEP_CASE", "SWEEP_LAM", "SWEEP_TF", "sweep_label",
           "sweep_sets", "PAIRS", "FAILURES"]

#: The cases of the sensor and failure variants of the measured-signal comparison.
SIGNAL_CASES = ("case_b_proposed", "case_b_comparison", "case_c_no_compensation")
#: The lambda x Tf sweep of the measured-signal comparison, on one case.
SWEEP_CASE = "case_b_proposed"
SWEEP_LAM = (0.3, 0.45, 0.6, 0.75, 0.9)
SWEEP_TF = (5.0, 10.0, 15.0, 20.0)

#: (oracle set, measured set, what differs), compared case by case.
PAIRS = (
    ("main", "measured", "as configured"),
    ("sat24", "measured_sat24", "+-24 V saturation"),
    ("encoders", "measured_encoders", "Aero 2 encoder resolution"),
    ("noise", "measured_noise", "1 mrad white sensor noise"),
    ("unequal", "measured_unequal", "lambda = (0.6, 0.8)"),
    ("input_gain", "measured_input_gain", "actuator 10 % weaker than the model"),
    ("section_v", "section_v_measured", "Section V settings, simulated"),
)
#: Measured-form variants without an oracle counterpart (the oracle uses none of it).
FAILURES = ("measured_dead_zone", "measured_paper_gains", "measured_no_rate_limit",
            "section_v_measured_matched")

#: The +-24 V saturation of Section V's channel range (the core's default limit).
SAT24 = {"saturation.enabled": True}
#: The Aero 2's encoders: 2880 (pitch) and 4096 (yaw) counts per revolution (aero2/IO.md).
_ENCODERS = {"sensor.resolution": (2 * math.pi / 2880, 2 * math.pi / 4096)}
_NOISE = {"sensor.noise": 1e-3, "sensor.seed": 7}


def signal_variants() -> tuple[Variant, ...]:
    """The run sets that compare the measured-signal form with the oracle one."""
    plant = PlantParams.paper()
    weak = {f"plant.{k}": 0.9 * getattr(plant, k) for k in ("Kpp", "Kpy", "Kyp", "Kyy")}
    # the paper's Section IV observer gains, which are the core's defaults
    paper_gains = {f"observer.{k}": getattr(Observer(), k) for k in ("P11", "P12", "P21", "P22")}
    few = SIGNAL_CASES
    sig = "signals"
    return (
        Variant("measured", "measured-signal form", {}, sig, "full", form="measured"),
        Variant("measured_sat24", "measured-signal form, +-24 V saturation", SAT24, sig,
                "full", form="measured"),
        Variant("encoders", "Aero 2 encoder resolution (2880 / 4096 counts per rev)",
                _ENCODERS, sig, "short", cases=few),
        Variant("measured_encoders", "measured-signal form, Aero 2 encoder resolution",
                _ENCODERS, sig, "short", form="measured", cases=few),
        Variant("noise", "white sensor noise, 1 mrad per integration step", _NOISE, sig,
                "short", cases=few),
        Variant("measured_noise", "measured-signal form, white sensor noise 1 mrad", _NOISE,
                sig, "short", form="measured", cases=few),
        Variant("unequal", "lambda = (0.6, 0.8): unequal channel faults",
                {"fault.lam": (0.6, 0.8)}, sig, "short", cases=few),
        Variant("measured_unequal", "measured-signal form, lambda = (0.6, 0.8)",
                {"fault.lam": (0.6, 0.8)}, sig, "short", form="measured", cases=few),
        Variant("input_gain", "actuator 10 % weaker than the model (plant Kpp..Kyy x 0.9)",
                weak, sig, "short", cases=few),
        Variant("measured_input_gain", "measured-signal form, actuator 10 % weaker than the "
                "model", weak, sig, "short", form="measured", cases=few),
        Variant("measured_dead_zone", "measured-signal form, model dead-zone slopes 10 % "
                "high (model_dead_zone.br, bl x 1.1)",
                {"model_dead_zone.br": 1.65, "model_dead_zone.bl": 1.595}, sig, "short",
                form="measured", cases=few),
        Variant("measured_paper_gains", "measured-signal form with the paper's observer gains "
                "(P11 = 500, P21 = 1)", paper_gains, sig, "short", form="measured", cases=few),
        Variant("measured_no_rate_limit", "measured-signal form, estimator.rate_limit = 0",
                {"estimator.rate_limit": 0.0}, sig, "short", form="measured", cases=few),
        Variant("section_v_measured", "Section V experiment settings, simulated, "
                "measured-signal form", {}, sig, "full", form="measured", cases=EXPERIMENT_CASES),
        Variant("section_v_measured_matched", "Section V settings, simulated, measured-signal "
                "form with the model set to the plant (PlantParams.aero2)",
                {"model": PlantParams.aero2()}, sig, "full", form="measured",
                cases=EXPERIMENT_CASES),
    )


def sweep_label(lam: float, tf: float) -> str:
    """The case label of one point of the lambda x Tf sweep."""
    return f"lam={lam:g},Tf={tf:g}"


def sweep_sets(out: Plan, keys: dict[str, str], quick: bool) -> None:
    """lambda x Tf on SWEEP_CASE, oracle and measured, each run to Tf + 6 s."""
    lams, tfs = ((0.6,), (10.0,)) if quick else (SWEEP_LAM, SWEEP_TF)
    for form in ("oracle", "measured"):
        v = Variant(f"sweep_{form}", f"lambda x Tf sweep on {SWEEP_CASE}, {form} signals", {},
                    "sweep", "short", form=form, cases=())
        out.sets[v.name] = v
        for lam in lams:
            for tf in tfs:
                sc = scenario_for(SWEEP_CASE, v, False).with_(
                    {"fault.lam": lam, "fault.Tf": tf, "simulation.t_end": tf + SHORT_AFTER_TF})
                if quick:
                    sc = at_horizon(sc, "short", True)
                out.add(v.name, sweep_label(lam, tf), sc, keys)
