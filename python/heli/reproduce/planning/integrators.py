"""Which integrator each run set uses (docs/reproduce.md, "Integrators").

Every set runs its presets as configured, RK4 at the presets' dt, unless it
is named in :data:`DP5_SETS` (or starts with a prefix of
:data:`DP5_PREFIXES`): those run the adaptive Dormand-Prince pair at
:data:`DP5`, for a fraction of RK4's time. A set belongs there only once
``tools/report_diff.py`` shows REPORT.md and metrics.md unchanged to their
printed digits with it; measured 2026-12-18, none is (the pair finds the
peaks of |u| that RK4 at 1e-4 s misses, and claim 8's verdicts move), so
both are empty. Besides, RK4 stays where it is the reference or the more
accurate: ``main``, ``section_v`` and their hardware variants (their runs are
drawn in the figures), the order check (it measures RK4's own order), and
every sampled-mode run (the sampled mode's plant sub-steps are RK4 on dt
whatever the setting)."""

from __future__ import annotations

import dataclasses
from typing import Any

from ...config import Scenario

__all__ = ["DP5", "DP5_SETS", "DP5_PREFIXES", "integrator_of", "with_integrator"]

#: The adaptive pair's tolerances (BENCHMARKS.md, "Integrators": at rtol =
#: atol = 1e-8 every metric of 30 s of Cases B, C and the Section V settings
#: is within 0.1 % of the converged reference, against 6 % to 11 % for RK4
#: at dt = 1e-4 on the peaks of |u|).
DP5: dict[str, Any] = {"simulation.integrator": "dp5", "simulation.rtol": 1e-8,
                       "simulation.atol": 1e-8}

#: The run sets that run the adaptive pair.
DP5_SETS: frozenset[str] = frozenset()
#: Prefixes of run-set names that run the adaptive pair (a set per design point).
DP5_PREFIXES: tuple[str, ...] = ()


def integrator_of(set_name: str) -> str:
    """"dp5" for a set of DP5_SETS / DP5_PREFIXES, else "rk4"."""
    return "dp5" if set_name in DP5_SETS or set_name.startswith(DP5_PREFIXES) else "rk4"


def with_integrator(set_name: str, scenario: Scenario) -> Scenario:
    """``scenario`` with its set's integrator: DP5 for a continuous-mode RK4
    run of a dp5 set, unchanged otherwise."""
    sim = scenario.simulation
    if (integrator_of(set_name) == "rk4" or sim.mode != "continuous"
            or sim.integrator != "rk4"):
        return scenario
    # replace(), not with_(): only the simulation section is converted again
    # (the core still validates the whole scenario), a fraction of with_()'s cost
    simulation = dataclasses.replace(sim, **{k.split(".")[1]: v for k, v in DP5.items()})
    return dataclasses.replace(scenario, simulation=simulation)
