"""What is kept of each run while the plan runs (:class:`Store`): its metrics
and trajectory measures always (the machine's too for the runs that replay
their rotors), its whole result only if a figure draws it;
and one case of one run set as the judging reads it (:class:`Entry`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from ...config import Scenario
from ...run.result import Result, describe_divergence
from ..planning.plan import Plan
from .machine import MachineMeasures
from .measures import Measures

__all__ = ["Entry", "Lookup", "Store"]


@dataclass(frozen=True)
class Entry:
    """One case of one run set, as the audit sees it."""

    case: str
    run_id: str
    aliases: tuple[str, ...]  # the cases of this set that are this same run
    scenario: Scenario
    metrics: dict
    measures: Measures

    @property
    def diverged(self) -> bool:
        return bool(self.metrics.get("diverged"))

    @property
    def divergence(self) -> str | None:
        """"diverged at t = .. s (reason: value > bound)", or None."""
        return describe_divergence(self.metrics)

    @property
    def amplitude(self) -> tuple[float, float]:
        return self.scenario.reference.amplitude

    @property
    def lam(self) -> float:
        return self.scenario.fault.lambda_target()


#: A run set's cases: case -> its :class:`Entry`.
Lookup = Callable[[str], Entry]


@dataclass
class Store:
    """What is kept of each run: metrics and measures always, the whole
    result only for runs a figure draws."""

    plan: Plan
    metrics: dict[str, dict] = field(default_factory=dict)
    measures: dict[str, Measures] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    results: dict[str, Result] = field(default_factory=dict)
    #: The identification of the shipped recording (:mod:`.identification`), once done.
    identification: tuple | None = None
    #: The machine's measures (running/machine.py) of the runs that replay their rotors.
    machine: dict[str, MachineMeasures] = field(default_factory=dict)

    def entry(self, set_name: str, case: str) -> Entry:
        run = self.plan.run_of(set_name, case)
        aliases = tuple(c for s, c in run.members if s == set_name)
        return Entry(case, run.id, aliases, run.scenario, self.metrics[run.id],
                     self.measures[run.id])

    def lookup(self, set_name: str) -> Lookup:
        return lambda case: self.entry(set_name, case)
