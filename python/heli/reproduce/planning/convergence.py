"""The order check's run set, ``half_dt``: each case of
:data:`CONVERGENCE_CASES` as configured at every step of :data:`ORDER_STEPS`
times the presets' dt (the judging is in :mod:`..judging.convergence`)."""

from __future__ import annotations

from .plan import Plan, Variant, scenario_for
from .variants import MAIN

__all__ = ["CONVERGENCE_CASES", "ORDER_STEPS", "HALF_STEP", "dt_label", "order_check_set"]

#: The cases checked at half the step (the issue asks for Case B and Case C).
CONVERGENCE_CASES = ("case_b_proposed", "case_b_comparison", "case_c_no_compensation")
#: The order check's steps, x the presets' dt: 2e-4, 1e-4 (``main``'s), 5e-5 s,
#: and 2.5e-5 s, on which a metric whose order is low on the first three is
#: judged again (its 2 dt outside the asymptotic range: judging/convergence.py).
ORDER_STEPS = (2.0, 1.0, 0.5, 0.25)

#: The order check's set: CONVERGENCE_CASES at every step of ORDER_STEPS.
HALF_STEP = Variant("half_dt", "simulation.dt x 2, x 1, x 1/2, x 1/4 (the order check)", {}, "check", "full")


def dt_label(case: str, dt: float) -> str:
    """The case label of one run of the order check: ``case,dt=2e-04``."""
    return f"{case},dt={dt:.0e}"


def order_check_set(out: Plan, keys: dict[str, str], quick: bool) -> None:
    """Add ``half_dt``: every case of the check at every step (dt x 1 is ``main``'s run)."""
    out.sets[HALF_STEP.name] = HALF_STEP
    for case in CONVERGENCE_CASES:
        base = scenario_for(case, MAIN, quick)
        for factor in ORDER_STEPS:
            dt = base.simulation.dt * factor
            out.add(HALF_STEP.name, dt_label(case, dt), base.with_({"simulation.dt": dt}), keys)
