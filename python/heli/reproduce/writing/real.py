"""The twin against a real Aero 2 in REPORT.md (docs/identification.md):
the recording, Quanser's set and the identified one on one figure
(``real_twin.png``) with the identification's tables (the same as the
docs', :func:`heli.identify.report.markdown`), then the Section V
controllers on the identified twin (:mod:`..judging.real`)."""

from __future__ import annotations

from pathlib import Path

from ...identify.report import draw, markdown
from ...io.paths import inside
from ..judging.outcome import Outcome
from ..judging.real import CLAIM, identified_finding
from ..judging.rules import FAILED_FRACTION
from .tables import markdown_table

__all__ = ["real_section", "draw_real_figure", "FIGURE"]

#: The figure's file name (png, svg).
FIGURE = "real_twin"


def real_section(o: Outcome) -> list[str]:
    """The report's section."""
    if o.identification is None or "identified_twin" not in o.store.plan.sets:
        return ["Not run."]
    ident, held, rotor, comparison = o.identification
    verdict, summary, rows = identified_finding(o.store)
    t_end = o.store.plan.run_of("identified_twin", "exp_b_proposed").scenario.simulation.t_end
    tables = markdown(ident, held, rotor, comparison).replace("### ", "### The twin against a real Aero 2: ")
    return [
        "A real Aero 2's recording (one machine, its yaw locked, 8 V on the pitch rotor for 88.8 s, shipped "
        "with heli), identified by `heli.identify` (docs/identification.md) and predicted by Quanser's "
        f"set and the identified one (figure `{FIGURE}.png`). These are measurements of a machine, "
        "then simulations of its twin.", "",
        *tables.splitlines()[1:], "",
        "### The Section V controllers on the identified twin", "",
        "The twin's settings (500 Hz, the Aero 2's encoders, 0.1 mrad of noise, the V.B gains, "
        "lambda = 0.7) on `PlantParams.aero2_identified_twin()`, the closest heli has to the machine "
        "the paper ran on.", "",
        *markdown_table(("claim", "rule", "verdict", "measured"),
                        [(CLAIM, f"each controller, oracle and measured form, stays inside the run's "
                                 f"bounds and envelope to t = {t_end:g} s and tracks after Tf with an RMS "
                                 f"within {FAILED_FRACTION:.0%} of the amplitude on both channels",
                          f"**{verdict}**", summary)]), "",
        *markdown_table(("controller (V.B gains)", "stable", "tracks", "tracking RMS after Tf (pitch / yaw)"),
                        rows), ""]


def draw_real_figure(o: Outcome, out: Path) -> list[Path]:
    """``real_twin.png`` and ``.svg``: the recording and the two sets' predictions."""
    if o.identification is None:
        return []
    paths = [inside(out, f"{FIGURE}.png"), inside(out, f"{FIGURE}.svg")]
    comparison = o.identification[3]
    draw(comparison, paths[0])
    draw(comparison, paths[1])
    return paths
