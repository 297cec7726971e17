"""The twin against a real Aero 2 (docs/identification.md): the Section V
controllers on the twin identified from a real machine's recording
(``PlantParams.aero2_identified_twin``: its pivot's gravity and bias, its
damping, its stops, its quadratic propeller and slew-limited amplifier),
with the twin's sampling, encoders and noise. Kind "twin": the run sets
``identified_twin`` (oracle form, with the LQR / PID baselines) and
``identified_twin_measured``. The identification itself is not a run of the
plan (:mod:`..running.identification`)."""

from __future__ import annotations

from typing import Any

from ...config import PlantParams
from .plan import Plan, Variant, scenario_for
from .twin import BASELINE_CASES, TWIN_CASES, TWIN_SETTINGS

__all__ = ["IDENTIFIED_SETTINGS", "IDENTIFIED_SETS", "real_sets"]

#: The twin's settings on the identified plant; the envelope beyond its
#: stops, which a falling body presses into (the stops are the plant's).
IDENTIFIED_SETTINGS: dict[str, Any] = {**TWIN_SETTINGS, "plant": PlantParams.aero2_identified_twin(),
                                       "simulation.envelope.pitch": 0.9}
#: (form, run set) of the identified twin.
IDENTIFIED_SETS = (("oracle", "identified_twin"), ("measured", "identified_twin_measured"))


def real_sets(out: Plan, keys: dict[str, str], quick: bool) -> None:
    """Add the identified twin's run sets to the plan (module docstring)."""
    for form, name in IDENTIFIED_SETS:
        v = Variant(name, f"Section V settings on the identified twin (aero2_identified_twin), {form} signals",
                    IDENTIFIED_SETTINGS, "twin", "full", form=form, cases=TWIN_CASES)
        out.sets[v.name] = v
        for case in TWIN_CASES + (BASELINE_CASES if form == "oracle" else ()):
            out.add(v.name, case, scenario_for(case, v, quick), keys)
