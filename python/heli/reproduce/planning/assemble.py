"""``plan()``: every run of ``heli reproduce``, its run sets added in a fixed
order (the first set to add a configuration names its run): the audit's
variants and the measured-signal sets, the lambda x Tf sweep, the Section V
settings, the order check, the LQR / PID sets, the design space, the twin,
the identified twin, the wind and what works on the machine."""

from __future__ import annotations

from .convergence import order_check_set
from .design import design_variants
from .lqr_pid import baseline_variants
from .machine import machine_sets
from .plan import Plan, add_set
from .real import real_sets
from .signals import sweep_sets
from .twin import twin_sets
from .variants import QUICK_VARIANTS, SECTION_V_SET, VARIANTS
from .wind import wind_sets

__all__ = ["plan"]


def plan(quick: bool = False) -> Plan:
    """Every run of ``heli reproduce``.

    Parameters
    ----------
    quick : bool, optional
        ``--quick``: fewer variants, 3 s, a coarser design space.

    Returns
    -------
    Plan
        Every run, and where each (set, case) pair finds its run.
    """
    out = Plan(quick=quick)
    keys: dict[str, str] = {}
    wanted = QUICK_VARIANTS if quick else tuple(v.name for v in VARIANTS)
    for variant in VARIANTS:
        if variant.name in wanted:
            add_set(out, keys, variant, quick)
    sweep_sets(out, keys, quick)
    add_set(out, keys, SECTION_V_SET, quick)
    order_check_set(out, keys, quick)
    for variant in baseline_variants():  # the LQR and PID baselines (lqr_pid.py)
        add_set(out, keys, variant, quick)
    for variant in design_variants(quick):  # the design space (design.py), a set per point
        add_set(out, keys, variant, quick)
    twin_sets(out, keys, quick)  # the twin (twin.py, docs/twin.md)
    real_sets(out, keys, quick)  # the identified twin (real.py, docs/identification.md)
    wind_sets(out, keys, quick)  # Section V's wind (wind.py)
    machine_sets(out, keys, quick)  # what works on the machine (machine.py, docs/ftc-machine.md)
    return out
