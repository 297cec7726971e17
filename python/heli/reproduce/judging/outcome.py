"""What one ``reproduce()`` found, handed from the judging to the writing
(:class:`Outcome`): what it kept of each run (its
:class:`~..running.store.Store`), the findings of every claim, the order
check's rows, the design space, and where it wrote and how long it took."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..planning.plan import Variant
from ..running.store import Store
from .convergence import OrderRow
from .design import ClaimSpace
from .finding import Finding

__all__ = ["Outcome"]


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
    wind: dict[str, Finding] = field(default_factory=dict)  # the wind claim (judging/wind.py)
    #: The identification of the shipped recording (running/identification.py):
    #: (Identification, Holdout, the 4 V check, Comparison), or None when not run.
    identification: tuple | None = None
    wall_s: float = 0.0
    cpu_s: float = 0.0
    phases: dict[str, float] = field(default_factory=dict)
