"""The run sets of the claims audit: Section IV as configured (``main``),
under hardware-faithful variants and under the other readings of the
paper's open choices (at the short horizon, beside ``short``), the Section V
settings simulated (``section_v``), and which of them ``--quick`` runs.
:data:`VARIANTS` ends with the measured-signal sets (:mod:`.signals`), in
the order the plan adds them."""

from __future__ import annotations

from .cases import SECTION_V
from .plan import Variant
from .signals import SAT24, signal_variants

__all__ = ["MAIN", "VARIANTS", "QUICK_VARIANTS", "SECTION_V_SET"]

#: Section IV as configured, the reference of the hardware variants.
MAIN = Variant("main", "as configured (the corrected readings, continuous RK4, no saturation)",
               {}, "baseline", "full")

VARIANTS = (
    MAIN,
    Variant("sat24", "+-24 V saturation (Section V's channel range)",
            SAT24, "hardware", "full",
            "saturation"),
    Variant("sampled_1000", "sampled controller at 1000 Hz (Euler, zero-order hold)",
            {"simulation.mode": "sampled"}, "hardware", "full",  # at the default sample_rate, 1000 Hz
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
    *signal_variants(),
)
#: The variants of ``--quick`` (fewer, for CI).
QUICK_VARIANTS = ("main", "sampled_1000", "c2_printed", "measured", "measured_noise", "noise")

#: Section V settings: as configured only (already saturated at 24 V).
SECTION_V_SET = Variant("section_v", "Section V experiment settings, simulated", {},
                        "baseline", "full", cases=SECTION_V)
