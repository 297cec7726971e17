"""What a plan is made of: a *run set* is a :class:`Variant` (overrides on
every case it runs) at a horizon; every (set, case) pair maps to one
:class:`Run`, and pairs whose scenarios are equal apart from ``name`` and
``description`` share it, so each distinct configuration is simulated once
(Cases 1.2, 2.2, 3.1, B and C "proposed" are one run in Section IV). The
:class:`Plan` holds every run and where each pair finds its run."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ...config import Scenario
from ...config.presets import preset
from .cases import SECTION_IV
from .integrators import with_integrator

__all__ = ["Variant", "Run", "Plan", "config_key", "at_horizon", "scenario_for", "add_set",
           "SHORT_AFTER_TF", "DESIGN_AFTER_TF", "QUICK_T_END", "QUICK_TF_SCALE"]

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
        # the set's integrator (integrators.py), then one run per configuration
        scenario = with_integrator(set_name, scenario)
        key = config_key(scenario)
        if key not in keys:
            run_id = f"{set_name}.{case}"
            # replace(), not with_(): only the name is new (still checked and
            # validated), so the sections need no conversion again.
            named = dataclasses.replace(scenario, name=run_id)
            self.runs[run_id] = Run(run_id, named)
            keys[key] = run_id
        run = self.runs[keys[key]]
        run.members.append((set_name, case))
        self.index[(set_name, case)] = run.id


def at_horizon(scenario: Scenario, horizon: str, quick: bool) -> Scenario:
    """The scenario at a set's horizon (``--quick`` shortens everything)."""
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
    base = at_horizon(preset(case if variant.form == "oracle" else f"{case}_measured"),
                      variant.horizon, quick)
    return base.with_(variant.adapt(base, variant.overrides) if variant.adapt else variant.overrides)


def add_set(out: Plan, keys: dict[str, str], variant: Variant, quick: bool) -> None:
    """Add a run set: every case of ``variant`` under it."""
    out.sets[variant.name] = variant
    for case in variant.cases:
        out.add(variant.name, case, scenario_for(case, variant, quick), keys)
