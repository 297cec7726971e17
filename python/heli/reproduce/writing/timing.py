"""REPORT.md's section "Runs and time": the wall and CPU time of this run,
its phases, and the summed run seconds per run set, against the target."""

from __future__ import annotations

import os

from ..judging.outcome import Outcome
from .tables import markdown_table

__all__ = ["TARGET_S", "time_by_set", "timing_section"]

#: The target for the whole command on the 2-core development machine (issue
#: 30: at most 120 s wall and 220 CPU-s; it was 4 minutes before).
TARGET_S = 120.0


def time_by_set(o: Outcome) -> list[tuple[str, int, str, str]]:
    """(run set, distinct runs, summed run seconds, share), largest first; a
    run shared by several sets counts under the first."""
    by_set: dict[str, list[float]] = {}
    sets = o.store.plan.sets
    design = sum(v.kind == "design" for v in sets.values())
    for rid, run in o.store.plan.runs.items():
        name = run.members[0][0]
        if sets[name].kind == "design":  # the design points as one row
            name = f"design_* ({design} points)"
        by_set.setdefault(name, []).append(o.store.seconds[rid])
    total = sum(sum(v) for v in by_set.values()) or 1.0
    return sorted(((n, len(v), f"{sum(v):.1f}", f"{sum(v) / total:.0%}") for n, v in by_set.items()),
                  key=lambda r: -float(r[2]))


def timing_section(o: Outcome) -> list[str]:
    """The section's lines."""
    rows = time_by_set(o)
    met = o.wall_s <= TARGET_S
    ph = o.phases
    lines = [f"Wall time of this run: **{o.wall_s:.1f} s** (CPU {o.cpu_s:.1f} s) on "
             f"{os.cpu_count()} cores: simulations {ph.get('simulation', 0):.1f} s, then "
             f"{ph.get('figures (after the simulations)', 0):.1f} s more for the figures still "
             f"being drawn (drawing takes {ph.get('figures (drawing, total)', 0):.1f} s in all, on "
             f"one thread beside the simulations). On average {o.cpu_s / o.wall_s:.2f} of the "
             f"{os.cpu_count()} cores worked for this command (CPU / wall); the rest went to "
             f"other work on the machine. Target {TARGET_S:g} s: "
             f"**{'met' if met else 'not met'}**.", ""]
    if not met:
        top = ", ".join(f"{r[0]} {r[3]}" for r in rows[:3])
        lines += [f"What dominates: the simulations, {o.phases.get('simulation', 0) / o.wall_s:.0%} "
                  f"of the wall time; of the summed run seconds: {top}.", ""]
    lines += ["Seconds per run are the wall time of each run on one thread; the runs share the "
              "cores with each other (and with anything else on the machine).", "",
              *markdown_table(("run set", "distinct runs", "summed run seconds", "share"), rows)]
    return lines
