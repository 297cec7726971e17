"""What ``reproduce()`` keeps and hands to the report: each run's metrics,
measures and (for the runs a figure draws) result (:class:`Store`), and the
findings, convergence rows and figures of the whole audit (:class:`Outcome`).
Its own module, so that the report's sections read it without importing the
pipeline that makes it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .audit import Entry

if TYPE_CHECKING:  # annotations only
    from ..run.result import Result
    from .audit import Finding
    from .cases import Plan, Variant
    from .convergence import OrderRow
    from .design import ClaimSpace
    from .measures import Measures

__all__ = ["Store", "Outcome"]


@dataclass
class Store:
    """What is kept of each run: metrics and measures always, the whole
    result only for runs a figure draws."""

    plan: Plan
    metrics: dict[str, dict] = field(default_factory=dict)
    measures: dict[str, Measures] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    results: dict[str, Result] = field(default_factory=dict)

    def entry(self, set_name: str, case: str) -> Entry:
        run = self.plan.run_of(set_name, case)
        aliases = tuple(c for s, c in run.members if s == set_name)
        return Entry(case, run.id, aliases, run.scenario, self.metrics[run.id],
                     self.measures[run.id])

    def lookup(self, set_name: str) -> Callable[[str], Entry]:
        return lambda case: self.entry(set_name, case)


@dataclass
class Outcome:
    """The audit of one ``reproduce()``: where it wrote, what it kept, what it
    found and how long it took (the report's sections read it)."""

    out: Path
    store: Store
    findings: dict[str, dict[str, Finding]]       # Section IV: set -> claim -> finding
    findings_v: dict[str, Finding]                 # Section V settings, simulated
    convergence: list[OrderRow]
    figures: list[Path]
    design: dict[str, dict[str, Finding]] = field(default_factory=dict)  # point -> claim -> finding
    design_space: dict[str, ClaimSpace] = field(default_factory=dict)    # claim -> over the points
    design_variants: list[Variant] = field(default_factory=list)
    wind: dict[str, Finding] = field(default_factory=dict)  # the wind claim (wind.py)
    wall_s: float = 0.0
    cpu_s: float = 0.0
    phases: dict[str, float] = field(default_factory=dict)
