"""Which runs ``heli reproduce`` makes: the paper's cases (presets), the variant
sets they are re-run under, the horizons, and the dedupe of identical runs.

A *run set* is a variant (overrides on every preset of a section) at a
horizon. Every (set, case) pair maps to one :class:`Run`; pairs whose
scenarios are equal apart from ``name`` and ``description`` share it, so each
distinct configuration is simulated once (Cases 1.2, 2.2, 3.1, B and C
"proposed" are one run in Section IV)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..config import PlantParams, Scenario
from ..config.presets import preset

__all__ = [
    "SECTION_IV", "SECTION_V", "CONVERGENCE_CASES", "Variant", "VARIANTS", "QUICK_VARIANTS",
    "HALF_STEP", "Run", "Plan", "plan", "SHORT_AFTER_TF", "QUICK_T_END", "QUICK_TF_SCALE",
    "config_key", "EXPERIMENT_CASES", "SIGNAL_CASES", "SWEEP_CASE", "SWEEP_LAM", "SWEEP_TF", "sweep_label",
    "ORDER_STEPS", "dt_label", "DESIGN_AFTER_TF", "scenario_for",
]

#: Section IV simulation cases (Figs. 3-7), in the paper's order.
SECTION_IV = (
    "case_1_1", "case_1_2", "case_1_3", "case_2_1", "case_2_2", "case_2_3",
    "case_3_1", "case_3_2", "case_b_proposed", "case_b_comparison",
    "case_c_proposed", "case_c_no_compensation",
)
#: Section V experiment settings (Figs. 9-13), run as simulations only.
SECTION_V = (
    "case_4_1", "case_4_2", "case_4_3", "case_5_1", "case_5_2", "case_5_3",
    "case_6_1", "case_6_2", "exp_b_proposed", "exp_b_comparison",
    "exp_c_proposed", "exp_c_no_compensation",
)
#: The experiment's controller cases (Figs. 12-13).
EXPERIMENT_CASES = ("exp_b_proposed", "exp_b_comparison", "exp_c_no_compensation")
#: The cases of the sensor and failure variants of the measured-signal comparison.
SIGNAL_CASES = ("case_b_proposed", "case_b_comparison", "case_c_no_compensation")
#: The lambda x Tf sweep of the measured-signal comparison, on one case.
SWEEP_CASE = "case_b_proposed"
SWEEP_LAM = (0.3, 0.45, 0.6, 0.75, 0.9)
SWEEP_TF = (5.0, 10.0, 15.0, 20.0)
#: The cases checked at half the step (the issue asks for Case B and Case C).
CONVERGENCE_CASES = ("case_b_proposed", "case_b_comparison", "case_c_no_compensation")
#: The order check's steps, x the presets' dt: 2e-4, 1e-4 (``main``'s), 5e-5 s,
#: and 2.5e-5 s, on which a metric whose order is low on the first three is
#: judged again (its 2 dt outside the asymptotic range: convergence.py).
ORDER_STEPS = (2.0, 1.0, 0.5, 0.25)

#: The short horizon of the variant sets: t_end = Tf + this. The first Tf + 6 s
#: of a run do not depend on t_end, so a short run is the start of the full one.
SHORT_AFTER_TF = 6.0
#: The design space's horizon, t_end = Tf + this: the 1 s transient after Tf
#: (QUICK_S) and as long again "after the transient", which the claims judge.
DESIGN_AFTER_TF = 2.0
#: ``--quick``: t_end and the factor on every Tf (10 s -> 1.5 s, 15 s -> 2.25 s).
QUICK_T_END = 3.0
QUICK_TF_SCALE = 0.15


@dataclass(frozen=True)
class Variant:
    """Overrides applied to every case of a run set."""

    name: str
    title: str
    overrides: dict[str, Any]
    #: "baseline", "hardware" (a more faithful model of the rig) or "reading"
    #: (another reading of an open choice of the paper).
    kind: str
    #: "full" (30 s), "short" (Tf + SHORT_AFTER_TF), "design" (Tf + DESIGN_AFTER_TF).
    horizon: str
    #: The README "open choices" row this variant changes.
    choice: str = ""
    #: "oracle" (the presets as the paper reads them) or "measured" (their
    #: measured-signal form, ``<case>_measured``).
    form: str = "oracle"
    #: The cases it runs (default: every Section IV case).
    cases: tuple[str, ...] = SECTION_IV
    #: (scenario, overrides) -> the overrides applied to that case (default: all).
    adapt: Callable[[Scenario, dict[str, Any]], dict[str, Any]] | None = None


_SAT24 = {"saturation.enabled": True, "saturation.limit": 24.0}
#: The Aero 2's encoders: 2880 (pitch) and 4096 (yaw) counts per revolution (aero2/IO.md).
_ENCODERS = {"sensor.resolution": (2 * math.pi / 2880, 2 * math.pi / 4096)}
_NOISE = {"sensor.noise": 1e-3, "sensor.seed": 7}


def _signal_variants() -> tuple[Variant, ...]:
    """The run sets that compare the measured-signal form with the oracle one."""
    plant = PlantParams.paper()
    weak = {f"plant.{k}": 0.9 * getattr(plant, k) for k in ("Kpp", "Kpy", "Kyp", "Kyy")}
    paper_gains = {"observer.P11": 500.0, "observer.P12": 500.0, "observer.P21": 1.0,
                   "observer.P22": 1.0}
    few = SIGNAL_CASES
    sig = "signals"
    return (
        Variant("measured", "measured-signal form", {}, sig, "full", form="measured"),
        Variant("measured_sat24", "measured-signal form, +-24 V saturation", _SAT24, sig,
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


VARIANTS = (
    Variant("main", "as configured (the corrected readings, continuous RK4, no saturation)",
            {}, "baseline", "full"),
    Variant("sat24", "+-24 V saturation (Section V's channel range)",
            {"saturation.enabled": True, "saturation.limit": 24.0}, "hardware", "full",
            "saturation"),
    Variant("sampled_1000", "sampled controller at 1000 Hz (Euler, zero-order hold)",
            {"simulation.mode": "sampled", "simulation.sample_rate": 1000.0}, "hardware", "full",
            "integrator"),
    Variant("sampled_500", "sampled controller at 500 Hz (Euler, zero-order hold)",
            {"simulation.mode": "sampled", "simulation.sample_rate": 500.0,
             "simulation.record_dt": 2e-3}, "hardware", "full", "integrator"),
    Variant("short", "as configured, short horizon (reference for the readings below)",
            {}, "baseline", "short"),
    Variant("c2_printed", "controller.c2_sign = \"printed\" (-c2 z2 in (53), (66))",
            {"controller.c2_sign": "printed"}, "reading", "short", "sign of c2 z2 in (53), (66)"),
    Variant("h_printed", "observer.h_law = \"printed\" (the bracket of (33) as printed)",
            {"observer.h_law": "printed"}, "reading", "short", "bracket of the fault law (33)"),
    Variant("rbf_diagonal", "RBF centres on the diagonal (rbf.*.layout = \"diagonal\")",
            {"rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"},
            "reading", "short", "RBF centre layout"),
    Variant("alpha1_filter", "controller.alpha1_dot = \"filter\" (command filter, tau = 5 ms)",
            {"controller.alpha1_dot": "filter"}, "reading", "short", "alpha1' in (53)"),
    # The measured-signal comparison (docs/measured-signals.md): kind "signals",
    # not part of the claims audit.
    *_signal_variants(),
)
#: The variants of ``--quick`` (fewer, for CI).
QUICK_VARIANTS = ("main", "sampled_1000", "c2_printed", "measured", "measured_noise", "noise")

#: The order check's set: CONVERGENCE_CASES at every step of ORDER_STEPS (in :func:`plan`).
HALF_STEP = Variant("half_dt", "simulation.dt x 2, x 1, x 1/2, x 1/4 (the order check)", {}, "check", "full")


def config_key(scenario: Scenario) -> str:
    """Identity of a configuration: its dict less name and description."""
    data = scenario.to_dict()
    data.pop("name"), data.pop("description")
    return json.dumps(data, sort_keys=True)


@dataclass
class Run:
    """One distinct simulation and every (set, case) it stands for."""

    id: str
    scenario: Scenario
    members: list[tuple[str, str]] = field(default_factory=list)

    @property
    def cost(self) -> float:
        """Relative cost for scheduling: steps times network size."""
        s = self.scenario.simulation
        evals = s.t_end * (s.sample_rate if s.mode == "sampled" else 4.0 / s.dt)
        return evals * self.scenario.rbf.nodes


@dataclass
class Plan:
    """Every run, and where each (set, case) pair finds its run."""

    quick: bool
    runs: dict[str, Run] = field(default_factory=dict)
    index: dict[tuple[str, str], str] = field(default_factory=dict)
    sets: dict[str, Variant] = field(default_factory=dict)

    def run_of(self, set_name: str, case: str) -> Run:
        return self.runs[self.index[(set_name, case)]]

    def cases(self, set_name: str) -> list[str]:
        return [c for (s, c) in self.index if s == set_name]

    def add(self, set_name: str, case: str, scenario: Scenario,
            keys: dict[str, str]) -> None:
        key = config_key(scenario)
        if key not in keys:
            run_id = f"{set_name}.{case}"
            named = scenario.with_({"name": run_id})
            self.runs[run_id] = Run(run_id, named)
            keys[key] = run_id
        run = self.runs[keys[key]]
        run.members.append((set_name, case))
        self.index[(set_name, case)] = run.id


def _horizon(scenario: Scenario, horizon: str, quick: bool) -> Scenario:
    """The scenario at the set's horizon (``--quick`` shortens everything)."""
    if quick:
        return scenario.with_({"simulation.t_end": QUICK_T_END,
                               "fault.Tf": scenario.fault.Tf * QUICK_TF_SCALE})
    after = {"short": SHORT_AFTER_TF, "design": DESIGN_AFTER_TF}.get(horizon)
    if after is not None:
        t_end = min(scenario.simulation.t_end, scenario.fault.Tf + after)
        return scenario.with_({"simulation.t_end": t_end})
    return scenario


def scenario_for(case: str, variant: Variant, quick: bool) -> Scenario:
    """The scenario of one case under one variant."""
    base = _horizon(preset(case if variant.form == "oracle" else f"{case}_measured"),
                    variant.horizon, quick)
    return base.with_(variant.adapt(base, variant.overrides) if variant.adapt else variant.overrides)


def dt_label(case: str, dt: float) -> str:
    """The case label of one run of the order check: ``case,dt=2e-04``."""
    return f"{case},dt={dt:.0e}"


def sweep_label(lam: float, tf: float) -> str:
    """The case label of one point of the lambda x Tf sweep."""
    return f"lam={lam:g},Tf={tf:g}"


def _sweep_sets(out: Plan, keys: dict[str, str], quick: bool) -> None:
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
                    sc = _horizon(sc, "short", True)
                out.add(v.name, sweep_label(lam, tf), sc, keys)


def _add_set(out: Plan, keys: dict[str, str], variant: Variant, quick: bool) -> None:
    out.sets[variant.name] = variant
    for case in variant.cases:
        out.add(variant.name, case, scenario_for(case, variant, quick), keys)


def plan(quick: bool = False) -> Plan:
    """Every run of ``heli reproduce`` (``--quick``: fewer variants, 3 s, a
    coarser design space)."""
    from .baselines import baseline_variants
    from .design import design_variants
    from .twin import twin_sets
    from .wind import wind_sets

    out = Plan(quick=quick)
    keys: dict[str, str] = {}
    wanted = QUICK_VARIANTS if quick else tuple(v.name for v in VARIANTS)
    for variant in VARIANTS:
        if variant.name in wanted:
            _add_set(out, keys, variant, quick)
    _sweep_sets(out, keys, quick)
    # Section V settings: as configured only (already saturated at 24 V).
    _add_set(out, keys, Variant("section_v", "Section V experiment settings, simulated", {},
                                "baseline", "full", cases=SECTION_V), quick)
    out.sets[HALF_STEP.name] = HALF_STEP
    for case in CONVERGENCE_CASES:
        base = scenario_for(case, VARIANTS[0], quick)
        for factor in ORDER_STEPS:
            dt = base.simulation.dt * factor
            out.add(HALF_STEP.name, dt_label(case, dt), base.with_({"simulation.dt": dt}), keys)
    for variant in baseline_variants():  # the LQR and PID baselines (baselines.py)
        _add_set(out, keys, variant, quick)
    for variant in design_variants(quick):  # the design space (design.py), a set per point
        _add_set(out, keys, variant, quick)
    twin_sets(out, keys, quick)  # the twin (twin.py, docs/twin.md)
    wind_sets(out, keys, quick)  # Section V's wind (wind.py)
    return out
