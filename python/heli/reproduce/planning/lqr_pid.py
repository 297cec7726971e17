"""The run sets of the LQR / PID comparison (docs/baselines.md): the Section
IV Case B / C settings and the Section V settings (55 nodes, lambda = 0.7,
+-24 V, the controller sampled at 500 Hz), each with the proposed
controller, the LQR and the PID. Judged in :mod:`..judging.lqr_pid`."""

from __future__ import annotations

from .plan import Variant

__all__ = ["BASELINES", "SETS", "baseline_variants"]

#: The baseline kinds, as ``controller.kind`` names them.
BASELINES = ("lqr", "pid")
#: Section V's sampled controller: 500 Hz, zero-order hold (the sampled_500 variant).
_SAMPLED_500 = {"simulation.mode": "sampled", "simulation.sample_rate": 500.0,
                "simulation.record_dt": 2e-3}
#: run set -> (title, the proposed controller's case, the cases of each
#: baseline, overrides). Cases B and C share their settings in each section
#: (only the paper's second controller differs), so their baseline runs are one.
SETS = {
    "baselines": ("Section IV Case B / C settings: proposed, LQR and PID", "case_b_proposed",
                  ("case_b", "case_c"), {}),
    "baselines_v": ("Section V settings, simulated, controller sampled at 500 Hz: proposed, "
                    "LQR and PID", "exp_b_proposed", ("exp_b", "exp_c"), _SAMPLED_500),
}


def baseline_variants() -> tuple[Variant, ...]:
    """The run sets of :data:`SETS` at the full horizon (``--quick`` shortens them)."""
    out = []
    for name, (title, proposed, prefixes, overrides) in SETS.items():
        cases = (proposed, *(f"{p}_{k}" for p in prefixes for k in BASELINES))
        out.append(Variant(name, title, overrides, "baselines", "full", cases=cases))
    return tuple(out)
